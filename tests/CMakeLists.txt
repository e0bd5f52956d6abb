# One GoogleTest executable per source folder; tests/<folder>/*.cpp mirror <folder>/.
# Labels: "fast" suites also run under ASan+UBSan in CI; "slow" ones only in the Release build.
include(GoogleTest)
function(granular_test_suite folder libs)
  file(GLOB SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(NOT SOURCES)
    return()
  endif()
  add_executable(test_${folder} ${SOURCES})
  target_link_libraries(test_${folder} PRIVATE ${libs} GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_${folder} PRIVATE
    GRANULAR_BINARY="$<TARGET_FILE:granular>"
    GRANULAR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(test_${folder} granular)
  # Tests named Slow* (suite or test) carry the "slow" label; the rest are "fast".
  gtest_discover_tests(test_${folder} TEST_FILTER "-*Slow*" PROPERTIES LABELS fast DISCOVERY_TIMEOUT 60)
  gtest_discover_tests(test_${folder} TEST_FILTER "*Slow*" PROPERTIES LABELS slow DISCOVERY_TIMEOUT 60)
endfunction()

granular_test_suite(engine granular_engine)
granular_test_suite(store granular_store)
granular_test_suite(sweeps granular_sweeps)
granular_test_suite(server granular_server)
granular_test_suite(e2e granular_server)
