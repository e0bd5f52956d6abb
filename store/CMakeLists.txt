# SQLite persistence: nothing else in the project talks SQL.
add_library(granular_store STATIC
  analysis_reads.cpp
  archive.cpp
  build_info.cpp
  calibrations.cpp
  campaigns.cpp
  checkpoints.cpp
  codec.cpp
  leases.cpp
  packings.cpp
  provenance.cpp
  refinements.cpp
  runner_lock.cpp
  runs.cpp
  schema.cpp
  slurm_jobs.cpp
  sqlite.cpp
  store.cpp
  transitions.cpp
  values.cpp
  warm_starts.cpp)
target_include_directories(granular_store PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(granular_store PUBLIC granular_engine granular_sched SQLite::SQLite3)
# Only build_info.cpp sees the version header and the flags: a new commit recompiles that file.
add_dependencies(granular_store granular_git_version)
set_source_files_properties(build_info.cpp PROPERTIES
  INCLUDE_DIRECTORIES ${GRANULAR_GENERATED_DIR}
  COMPILE_DEFINITIONS "GRANULAR_COMPILER_FLAGS=\"${GRANULAR_COMPILER_FLAGS}\"")
