# The DEM core: a pure library (no I/O, threads, JSON, SQL or HTTP).
add_library(granular_engine STATIC
  checkpoint/archive.cpp
  cost.cpp
  dynamics/cell_builder.cpp
  dynamics/coarse_pairs.cpp
  dynamics/instability.cpp
  dynamics/integrator.cpp
  dynamics/rescale_shear.cpp
  dynamics/wall_backing.cpp
  dynamics/wall_feedback.cpp
  identity.cpp
  measure/contacts.cpp
  measure/local_shear_rate.cpp
  measure/profile.cpp
  measure/stress.cpp
  neighbour/cell_grid.cpp
  neighbour/spatial_order.cpp
  neighbour/verlet_list.cpp
  results.cpp
  run/ledger.cpp
  run/preparation.cpp
  run/rate_control.cpp
  run/record.cpp
  run/results.cpp
  run/sampler.cpp
  run/state_fields.cpp
  run/stopping.cpp
  schema/parameter_fields.cpp
  schema/run_statuses.cpp
  schema/statistic_fields.cpp
  simulation.cpp
  statistics/block_average.cpp
  statistics/convergence.cpp
  statistics/equilibration.cpp
  statistics/steady_state.cpp
  validate.cpp)
target_include_directories(granular_engine PUBLIC ${CMAKE_SOURCE_DIR})
# -fno-math-errno: the engine never reads errno, and without it std::sqrt keeps a branch to the
# libm call for negative arguments, which stops the pair loop's geometry pass from vectorizing.
# Release builds target x86-64-v3 (AVX2 + FMA: every x86 server since 2013–2015): 20 % faster
# than x86-64-v2 on the paper's scene (bench/engine_step_bench, docs/perf). FMA changes the last
# bits of results, so a Release and a Debug/sanitizer build do not agree bit for bit; every run
# of one binary is still bit-reproducible. `granular` checks the CPU at start-up
# (cli/main.cpp). For an older CPU: -DGRANULAR_MARCH=x86-64-v2.
# The engine's code generation as a target of its own, so that whatever else compiles the
# engine's header templates (bench/) compiles them the same way.
add_library(granular_engine_codegen INTERFACE)
target_compile_options(granular_engine_codegen INTERFACE -fno-math-errno $<$<CONFIG:Release>:-O3 -march=${GRANULAR_MARCH}>)
target_link_libraries(granular_engine PRIVATE granular_engine_codegen)
target_compile_definitions(granular_engine PUBLIC $<$<CONFIG:Release>:GRANULAR_ENGINE_MARCH="${GRANULAR_MARCH}">)
