# The command line: the `granular` executable and its subcommands (commands.hpp lists them).
add_library(granular_cli_args STATIC cli_args.cpp)
target_include_directories(granular_cli_args PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(granular_cli_args PUBLIC granular_spelling)

# `simulate` runs the engine alone: it links the engine, the JSON of its results and the flags,
# and neither the store nor HTTP.
add_library(granular_simulate_command STATIC commands/simulate.cpp)
target_link_libraries(granular_simulate_command PUBLIC granular_cli_args granular_engine
                      granular_results_json nlohmann_json::nlohmann_json)

# The commands over campaigns, the store and the service.
add_library(granular_commands STATIC
  commands/analyse.cpp
  commands/archive.cpp
  commands/campaigns.cpp
  commands/export.cpp
  commands/plan.cpp
  commands/run.cpp
  commands/schema.cpp
  commands/serve.cpp
  commands/slurm.cpp
  commands/worker.cpp
  progress_log.cpp)
target_link_libraries(granular_commands PUBLIC granular_cli_args granular_server)
# The JSON and HTTP headers most of these include, parsed once (tests/CMakeLists.txt).
target_precompile_headers(granular_commands PRIVATE <nlohmann/json.hpp> <httplib.h>)

add_executable(granular main.cpp)
target_link_libraries(granular PRIVATE granular_commands granular_simulate_command granular_store)
