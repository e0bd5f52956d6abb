# The HTTP API and the `granular` executable (CLI subcommands).
file(GLOB_RECURSE SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM SERVER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(granular_server STATIC ${SERVER_SOURCES})
target_include_directories(granular_server PUBLIC ${CMAKE_SOURCE_DIR})
find_library(HTTPLIB_LIBRARY cpp-httplib REQUIRED)
target_link_libraries(granular_server PUBLIC granular_sweeps granular_store granular_engine
                      nlohmann_json::nlohmann_json ${HTTPLIB_LIBRARY} Threads::Threads)
target_compile_definitions(granular_server PUBLIC
  GRANULAR_GIT_VERSION="${GRANULAR_GIT_VERSION}"
  GRANULAR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_executable(granular main.cpp)
target_link_libraries(granular PRIVATE granular_server)
