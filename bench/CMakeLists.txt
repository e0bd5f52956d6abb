# Benchmarks: throughput per stage, time-to-accuracy, stability, the LAMMPS side-by-side.
find_package(benchmark REQUIRED)
foreach(name engine_step_bench shear_instructions synthetic_campaigns)
  add_executable(${name} ${name}.cpp)
  # The stage benchmarks instantiate the engine's header templates (the pair loop) here: compile
  # them as the engine is compiled (granular_engine_codegen), or they would time other code.
  target_link_libraries(${name} PRIVATE granular_engine granular_engine_codegen benchmark::benchmark Threads::Threads)
endforeach()
# The read-path benchmark's data: synthetic campaigns written through the store's API.
target_link_libraries(synthetic_campaigns PRIVATE granular_sweeps granular_store)
