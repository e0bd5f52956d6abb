# Campaign logic: sweep spec -> runs, plan and runners, run lifecycle, fits, crossovers.
add_library(granular_sweeps STATIC
  analysis/campaign_analysis.cpp
  analysis/crossovers.cpp
  analysis/fit_curves.cpp
  analysis/gamma_pdf_fit.cpp
  analysis/least_squares.cpp
  analysis/observations.cpp
  analysis/power_laws.cpp
  analysis/simple_shear.cpp
  campaign_runner.cpp
  cost.cpp
  json_input.cpp
  plan.cpp
  progress_report.cpp
  run_executor.cpp
  run_lifecycle.cpp
  spelling.cpp
  store_sink.cpp
  sweep_spec.cpp
  thread_pool_runner.cpp
  warm_start_handover.cpp
  warm_start_lines.cpp)
target_include_directories(granular_sweeps PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(granular_sweeps PUBLIC granular_engine granular_sched granular_store Eigen3::Eigen
                      nlohmann_json::nlohmann_json Threads::Threads)
