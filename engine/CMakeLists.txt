# The DEM core: a pure library (no I/O, threads, JSON, SQL or HTTP).
file(GLOB_RECURSE ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(granular_engine STATIC ${ENGINE_SOURCES})
target_include_directories(granular_engine PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_options(granular_engine PRIVATE $<$<CONFIG:Release>:-O3 -march=x86-64-v2>)
