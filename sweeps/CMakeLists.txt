# "Did you mean" for misspelt names, on its own: the command line's flags use it without the rest.
add_library(granular_spelling STATIC spelling.cpp)
target_include_directories(granular_spelling PUBLIC ${CMAKE_SOURCE_DIR})

# Campaign logic: sweep file -> runs, plan and runners, run lifecycle, the cost model.
add_library(granular_sweeps STATIC
  campaign_runner.cpp
  cost.cpp
  cost_calibration.cpp
  machine_calibration.cpp
  rate_probe.cpp
  json_input.cpp
  plan.cpp
  progress_report.cpp
  run_executor.cpp
  run_lifecycle.cpp
  store_sink.cpp
  sweep_file.cpp
  sweep_grid.cpp
  sweep_refine.cpp
  sweep_values.cpp
  thread_pool_runner.cpp
  warm_start_handover.cpp
  warm_start_lines.cpp)
target_include_directories(granular_sweeps PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(granular_sweeps PUBLIC granular_engine granular_sched granular_store granular_spelling
                      nlohmann_json::nlohmann_json Threads::Threads)
