# One GoogleTest executable per source folder; tests/<folder>/*_test.cpp mirror <folder>/.
# Labels: "fast" suites also run under ASan+UBSan in CI; "slow" ones only in the Release build.
find_package(GTest REQUIRED)
include(GoogleTest)
function(granular_test_suite folder libs)
  list(TRANSFORM ARGN PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/ OUTPUT_VARIABLE SOURCES)
  add_executable(test_${folder} ${SOURCES})
  target_link_libraries(test_${folder} PRIVATE ${libs} GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_${folder} PRIVATE
    GRANULAR_BINARY="$<TARGET_FILE:granular>"
    GRANULAR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(test_${folder} granular)
  # Test code is not the hot path (the libraries it links keep -O3): -O1 halves the compile time
  # of a test file (26 -> 12 s for api_test.cpp), and the CI compiles them all twice.
  target_compile_options(test_${folder} PRIVATE $<$<CONFIG:Release>:-O1>)
  # GCC 12 at -O3 reports std::string copies in test bodies as out of bounds (GCC PR 105651, a
  # false positive of -Warray-bounds and -Wstringop-overflow through inlined char_traits; it
  # appears or not with the include order). The sanitizer build runs these tests and catches a
  # real overflow.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(test_${folder} PRIVATE -Wno-array-bounds -Wno-stringop-overflow)
  endif()
  # Tests named Slow* (suite or test) carry the "slow" label; the rest are "fast".
  gtest_discover_tests(test_${folder} TEST_FILTER "-*Slow*" PROPERTIES LABELS fast DISCOVERY_TIMEOUT 60)
  gtest_discover_tests(test_${folder} TEST_FILTER "*Slow*" PROPERTIES LABELS slow DISCOVERY_TIMEOUT 60)
endfunction()

granular_test_suite(engine granular_engine
  cell_builder_test.cpp
  checkpoint_test.cpp
  contact_law_test.cpp
  cost_test.cpp
  hash_test.cpp
  measure_contacts_test.cpp
  measure_local_shear_rate_test.cpp
  measure_profile_test.cpp
  measure_stress_test.cpp
  pair_loop_test.cpp
  preparation_test.cpp
  run_ledger_test.cpp
  run_preparation_test.cpp
  run_rate_control_test.cpp
  run_record_test.cpp
  run_results_test.cpp
  run_sampler_test.cpp
  run_stopping_test.cpp
  schema_run_statuses_test.cpp
  schema_parameter_fields_test.cpp
  simulation_gamma_displacement_test.cpp
  simulation_test.cpp
  spatial_order_test.cpp
  stability_corners_test.cpp
  statistics_block_average_test.cpp
  statistics_convergence_test.cpp
  statistics_equilibration_test.cpp
  statistics_steady_state_test.cpp
  wall_control_test.cpp
  wall_feedback_test.cpp
  wall_backing_test.cpp
  warm_start_test.cpp)

granular_test_suite(sched granular_sched
  planner_test.cpp)

# Writes the checkpoint fixtures of checkpoint_format_test.cpp in this build's format
# (tests/engine/tools/write_checkpoint_fixture.cpp says how the committed format-9 ones were made).
add_executable(write_checkpoint_fixture engine/tools/write_checkpoint_fixture.cpp)
target_link_libraries(write_checkpoint_fixture PRIVATE granular_engine granular_engine_codegen GTest::gtest)

# The format-9 fixtures hold the bits of the engine's Release code generation: their test is
# compiled with it (granular_engine_codegen), alone, so that no header template of the engine
# is taken from a test object compiled otherwise.
add_executable(test_checkpoint_format engine/checkpoint_format_test.cpp)
target_link_libraries(test_checkpoint_format PRIVATE granular_engine granular_engine_codegen GTest::gtest GTest::gtest_main)
target_compile_definitions(test_checkpoint_format PRIVATE GRANULAR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(test_checkpoint_format PRIVATE -Wno-array-bounds -Wno-stringop-overflow)
endif()
gtest_discover_tests(test_checkpoint_format PROPERTIES LABELS fast DISCOVERY_TIMEOUT 60)

# The narrow phase's lanes against its scalar pairs: only the engine's Release code generation
# has the lanes (AVX2 and FMA).
add_executable(test_narrow_phase engine/narrow_phase_test.cpp)
target_link_libraries(test_narrow_phase PRIVATE granular_engine granular_engine_codegen GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_narrow_phase PROPERTIES LABELS fast DISCOVERY_TIMEOUT 60)

granular_test_suite(store granular_store
  analysis_reads_test.cpp
  archive_test.cpp
  calibrations_test.cpp
  campaigns_test.cpp
  concurrency_test.cpp
  leases_test.cpp
  records_test.cpp
  refinements_test.cpp
  results_test.cpp
  runner_lock_test.cpp
  schema_test.cpp
  transaction_test.cpp
  transitions_test.cpp)

granular_test_suite(sweeps granular_sweeps
  campaign_runner_test.cpp
  campaign_warm_start_test.cpp
  cost_calibration_test.cpp
  cost_test.cpp
  json_input_test.cpp
  plan_test.cpp
  progress_report_test.cpp
  run_lifecycle_test.cpp
  sweep_file_test.cpp
  thread_pool_runner_test.cpp)

granular_test_suite(analysis granular_analysis
  campaign_test.cpp
  crossover_test.cpp
  gamma_pdf_test.cpp
  insufficient_test.cpp
  power_law_test.cpp
  readings_test.cpp
  refinement_additions_test.cpp
  refinement_test.cpp
  simple_shear_test.cpp)

granular_test_suite(server granular_server
  analysis_cache_test.cpp
  api_exclusions_test.cpp
  api_schema_test.cpp
  api_faults_test.cpp
  api_input_test.cpp
  api_json_test.cpp
  api_test.cpp
  api_transitions_test.cpp
  backoff_test.cpp
  compression_test.cpp
  http_fuzz_test.cpp
  json_fields_test.cpp
  local_workers_test.cpp
  refine_round_test.cpp
  refine_serve_test.cpp
  remote_sink_test.cpp
  results_json_test.cpp
  slurm_client_test.cpp
  slurm_command_test.cpp
  slurm_script_test.cpp
  slurm_squeue_test.cpp
  subprocess_test.cpp
  worker_protocol_test.cpp)

granular_test_suite(e2e granular_server
  analyse_command_test.cpp
  campaign_page_browser_test.cpp
  campaign_resume_test.cpp
  dashboard_browser_test.cpp
  demo_delivery_test.cpp
  hostile_input_test.cpp
  plan_test.cpp
  progress_log_test.cpp
  refine_campaign_test.cpp
  schema_command_test.cpp
  server_faults_test.cpp
  shared_database_test.cpp
  store_faults_test.cpp
  simulate_test.cpp
  slurm_campaign_test.cpp
  slurm_submit_test.cpp
  wall_impermeability_test.cpp
  worker_campaign_test.cpp)

# Precompiled headers: GoogleTest in every suite, and the JSON and HTTP headers the server and
# end-to-end suites include in nearly every file. Parsing them costs ~9 s of the ~20 s a test file
# takes to compile (-O3); the CI builds everything twice from nothing (Release, then the
# sanitizers). A header that cannot use the PCH (other flags) is parsed as usual.
foreach(folder engine store sweeps analysis)
  target_precompile_headers(test_${folder} PRIVATE <gtest/gtest.h>)
endforeach()
foreach(folder server e2e)
  target_precompile_headers(test_${folder} PRIVATE <gtest/gtest.h> <nlohmann/json.hpp> <httplib.h>)
endforeach()

# The hostile-input fuzz against the real `serve` binary on a real store (scripts/fuzz_serve.py,
# docs/reliability.md): mutated sweep bodies and worker messages, no 5xx, no dropped connection,
# the server healthy and the store intact after. CI runs a 3000 + 3000 pass (a few seconds; the
# sanitizer build runs it too); the 10 000 + 10 000 pass of the docs is the same command.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND)
  add_test(NAME FuzzServe.MutatedSweepsAndWorkerMessages
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/fuzz_serve.py --binary $<TARGET_FILE:granular>
                   --sweeps 3000 --messages 3000 --seed 2)
  set_tests_properties(FuzzServe.MutatedSweepsAndWorkerMessages PROPERTIES LABELS fast TIMEOUT 600)
  # A results page generated from its committed store: the page must be what the store gives.
  add_test(NAME DocsPages.DeltaHAgainstWallMassIsWhatItsCommittedStoreGives
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/docs/results/data/dH_wall_mass/make_page.py
                   --binary $<TARGET_FILE:granular> --check)
  set_tests_properties(DocsPages.DeltaHAgainstWallMassIsWhatItsCommittedStoreGives PROPERTIES LABELS fast TIMEOUT 120)
  # docs/results/dH_wall_control.md (δH under the seed's pressure-feedback wall) from its committed stores.
  add_test(NAME DocsPages.DeltaHUnderTheFeedbackWallIsWhatItsCommittedStoresGive
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/docs/results/data/validation_e11/dH_wall_control_page.py
                   --binary $<TARGET_FILE:granular> --check)
  set_tests_properties(DocsPages.DeltaHUnderTheFeedbackWallIsWhatItsCommittedStoresGive PROPERTIES LABELS fast TIMEOUT 120)
  # docs/results/validation.md, counting.md's table and the README's law summary from their
  # committed stores (docs/results/data/validation_e11/): no number typed by hand. About 3 s in
  # Release; under the sanitizers 150 s while each of its some 35 analyses fitted every run's Γ̇
  # p.d.f., now only the one that reads them does (analyse --no-gamma-pdf for the others).
  add_test(NAME DocsPages.ValidationPageIsWhatItsCommittedStoresGive
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/docs/results/data/validation_e11/make_page.py
                   --binary $<TARGET_FILE:granular> --check)
  set_tests_properties(DocsPages.ValidationPageIsWhatItsCommittedStoresGive PROPERTIES LABELS fast TIMEOUT 900)
  # docs/results/isostatic_refine.md and its figure (issue 25: the lines found by refinement) from
  # the refined campaign's committed store.
  add_test(NAME DocsPages.IsostaticRefinePageIsWhatItsCommittedStoreGives
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/docs/results/data/isostatic_refine/make_page.py
                   --binary $<TARGET_FILE:granular> --check)
  set_tests_properties(DocsPages.IsostaticRefinePageIsWhatItsCommittedStoreGives PROPERTIES LABELS fast TIMEOUT 300)
  # docs/results/isostatic_stiff.md and its figure (issue 25: the line at S 1000 and 2000, and β
  # over S 20-2000) from its campaign's committed store and logs.
  add_test(NAME DocsPages.IsostaticStiffPageIsWhatItsCommittedStoreGives
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/docs/results/data/isostatic_stiff/make_page.py
                   --binary $<TARGET_FILE:granular> --check)
  set_tests_properties(DocsPages.IsostaticStiffPageIsWhatItsCommittedStoreGives PROPERTIES LABELS fast TIMEOUT 300)
  # docs/results/definitions.md's dGamma_mean_rate tables from their committed store.
  add_test(NAME DocsPages.GammaMeanRateTableIsWhatItsCommittedStoreGives
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/docs/results/data/validation_e11/gamma_mean_rate.py --check)
  set_tests_properties(DocsPages.GammaMeanRateTableIsWhatItsCommittedStoreGives PROPERTIES LABELS fast TIMEOUT 60)
  # The LAMMPS side by side of mu(S) at mu_p 0: the page from its committed JSON (runs no simulation).
  add_test(NAME DocsPages.MuOfSAgainstLammpsIsWhatItsCommittedJsonGives
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/docs/results/data/mu_peer/make_page.py --check)
  set_tests_properties(DocsPages.MuOfSAgainstLammpsIsWhatItsCommittedJsonGives PROPERTIES LABELS fast TIMEOUT 60)
endif()
