# SQLite persistence: nothing else in the project talks SQL.
file(GLOB_RECURSE STORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(granular_store STATIC ${STORE_SOURCES})
target_include_directories(granular_store PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(granular_store PUBLIC granular_engine SQLite::SQLite3)
target_compile_definitions(granular_store PRIVATE
  GRANULAR_GIT_VERSION="${GRANULAR_GIT_VERSION}"
  GRANULAR_COMPILER_FLAGS="${GRANULAR_COMPILER_FLAGS}")
