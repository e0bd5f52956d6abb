cmake_minimum_required(VERSION 3.25)
project(granular VERSION 0.1.0 LANGUAGES CXX)

# One build for everything; Release unless asked otherwise.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# A rebuild of an unchanged file (a second build tree, the sanitizer build of CI) comes from
# ccache when it is installed; nothing changes without it.
find_program(GRANULAR_CCACHE ccache)
if(GRANULAR_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${GRANULAR_CCACHE})
endif()
include(GNUInstallDirs)

# The tests need GoogleTest and the benchmarks Google Benchmark; a user build needs neither (they
# default to ON only when the library is installed; -DBUILD_TESTING=ON insists).
find_package(GTest QUIET)
find_package(benchmark QUIET)
option(BUILD_TESTING "Build the tests (needs GoogleTest)" ${GTest_FOUND})
option(GRANULAR_BENCH "Build the benchmarks in bench/ (needs Google Benchmark)" ${benchmark_FOUND})
option(GRANULAR_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
# Developer and CI builds (scripts/build.sh, scripts/test.sh) turn warnings into errors; a user's
# newer compiler with new warnings still builds.
option(GRANULAR_WERROR "Treat warnings as errors" OFF)

add_compile_options(-Wall -Wextra $<$<BOOL:${GRANULAR_WERROR}>:-Werror>)
if(GRANULAR_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(SQLite3 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

# Provenance: the code version from git, computed at build time (cmake/git_version.cmake), so a
# commit never leaves a stale version in the binary.
set(GRANULAR_GENERATED_DIR ${CMAKE_BINARY_DIR}/generated)
add_custom_target(granular_git_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
          -DOUTPUT=${GRANULAR_GENERATED_DIR}/granular_git_version.hpp
          -DFALLBACK=${PROJECT_VERSION} -P ${CMAKE_SOURCE_DIR}/cmake/git_version.cmake
  BYPRODUCTS ${GRANULAR_GENERATED_DIR}/granular_git_version.hpp
  COMMENT "Code version from git describe")
# The engine's -march in Release builds (engine/CMakeLists.txt explains the choice).
set(GRANULAR_MARCH "x86-64-v3" CACHE STRING "-march of the engine in Release builds")
# The flags the engine is compiled with in the configuration being built (recorded with each run).
set(GRANULAR_COMPILER_FLAGS
    "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} $<CONFIG> ${CMAKE_CXX_FLAGS}\
$<$<CONFIG:Release>: ${CMAKE_CXX_FLAGS_RELEASE} -O3 -march=${GRANULAR_MARCH}>\
$<$<CONFIG:Debug>: ${CMAKE_CXX_FLAGS_DEBUG}>\
$<$<CONFIG:RelWithDebInfo>: ${CMAKE_CXX_FLAGS_RELWITHDEBINFO}>\
$<$<CONFIG:MinSizeRel>: ${CMAKE_CXX_FLAGS_MINSIZEREL}> -fno-math-errno\
$<$<BOOL:${GRANULAR_SANITIZE}>: -fsanitize=address,undefined>")

add_subdirectory(engine)
add_subdirectory(sched)
add_subdirectory(store)
add_subdirectory(sweeps)
add_subdirectory(analysis)
add_subdirectory(server)
add_subdirectory(cli)

if(BUILD_TESTING)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GRANULAR_BENCH AND NOT GRANULAR_SANITIZE)
  add_subdirectory(bench)
endif()

# `cmake --install build [--prefix P]`: P/bin/granular, the dashboard in P/share/granular/web (found
# relative to the binary, see server/web_root.cpp) and the example sweeps in P/share/granular/sweeps.
install(TARGETS granular RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY web/ DESTINATION ${CMAKE_INSTALL_DATADIR}/granular/web
        PATTERN node_modules EXCLUDE PATTERN tests EXCLUDE
        PATTERN package.json EXCLUDE PATTERN package-lock.json EXCLUDE)
# The plotting library, if `npm install` was run in web/ (the dashboard says so when it is missing).
install(FILES web/node_modules/plotly.js-dist-min/plotly.min.js
        DESTINATION ${CMAKE_INSTALL_DATADIR}/granular/web/node_modules/plotly.js-dist-min OPTIONAL)
install(DIRECTORY sweeps/examples/ DESTINATION ${CMAKE_INSTALL_DATADIR}/granular/sweeps)
