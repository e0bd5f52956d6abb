# The one mapping of a run's parameters and results to JSON (results_json.hpp): the HTTP API, the
# worker protocol and the command line (`simulate --json`, `export`) share it, so it builds
# without HTTP.
add_library(granular_results_json STATIC results_json.cpp)
target_include_directories(granular_results_json PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(granular_results_json PUBLIC granular_engine nlohmann_json::nlohmann_json)

# The HTTP service (the API, the dashboard's files, local workers, Slurm) and both sides of the
# worker protocol.
add_library(granular_server STATIC
  http/analysis_routes.cpp
  http/api.cpp
  http/api_json.cpp
  http/campaign_costs.cpp
  http/campaign_routes.cpp
  http/refinement_json.cpp
  http/compression.cpp
  http/dashboard_routes.cpp
  http/route_helpers.cpp
  http/run_routes.cpp
  http/schema_routes.cpp
  http/slurm_routes.cpp
  http/work_routes.cpp
  campaign_refinement.cpp
  cost_json.cpp
  json_fields.cpp
  listen_socket.cpp
  local_workers.cpp
  remote_sink.cpp
  run_parameters_json.cpp
  schema_json.cpp
  slurm_client.cpp
  slurm_poller.cpp
  slurm_script.cpp
  slurm_squeue.cpp
  subprocess.cpp
  web_root.cpp
  work_client.cpp
  worker_protocol.cpp)
target_include_directories(granular_server PUBLIC ${CMAKE_SOURCE_DIR})
# Debian's libcpp-httplib is compiled with OpenSSL, zlib and Brotli support: its pkg-config file
# hands every user the same CPPHTTPLIB_*_SUPPORT definitions, so that the header's classes have
# the layout the library was built with, and responses are gzip-compressed for a client that
# accepts it (a 10 000-run campaign's /fits is 17 MB of JSON).
find_package(PkgConfig REQUIRED)
find_package(ZLIB REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
target_link_libraries(granular_server PUBLIC granular_analysis granular_sweeps granular_results_json
                      granular_store granular_engine nlohmann_json::nlohmann_json PkgConfig::HTTPLIB ZLIB::ZLIB Threads::Threads)
# The dashboard of an installed binary, relative to its folder (see web_root.cpp).
file(RELATIVE_PATH GRANULAR_INSTALLED_WEB_ROOT ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_DATADIR}/granular/web)
set_source_files_properties(web_root.cpp PROPERTIES COMPILE_DEFINITIONS
  "GRANULAR_INSTALLED_WEB_ROOT=\"${GRANULAR_INSTALLED_WEB_ROOT}\";GRANULAR_SOURCE_DIR=\"${CMAKE_SOURCE_DIR}\"")
# The JSON and HTTP headers nearly every file here includes, parsed once (tests/CMakeLists.txt).
target_precompile_headers(granular_server PRIVATE <nlohmann/json.hpp> <httplib.h>)
