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

option(GRANULAR_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(GRANULAR_BENCH "Build the benchmarks in bench/" ON)

add_compile_options(-Wall -Wextra -Werror)
if(GRANULAR_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(SQLite3 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(GTest REQUIRED)

# Provenance: the code version from git, fixed at configure time.
execute_process(COMMAND git describe --always --dirty --tags
                WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE GRANULAR_GIT_VERSION OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET)
if(NOT GRANULAR_GIT_VERSION)
  set(GRANULAR_GIT_VERSION "unknown")
endif()
set(GRANULAR_COMPILER_FLAGS "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} ${CMAKE_BUILD_TYPE} ${CMAKE_CXX_FLAGS_RELEASE}")

add_subdirectory(engine)
add_subdirectory(store)
add_subdirectory(sweeps)
add_subdirectory(server)

enable_testing()
add_subdirectory(tests)
if(GRANULAR_BENCH AND NOT GRANULAR_SANITIZE)
  add_subdirectory(bench)
endif()
