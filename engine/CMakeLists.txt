# The DEM core: a pure library (no I/O, threads, JSON, SQL or HTTP).
file(GLOB_RECURSE ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(granular_engine STATIC ${ENGINE_SOURCES})
target_include_directories(granular_engine PUBLIC ${CMAKE_SOURCE_DIR})
# -fno-math-errno: the engine never reads errno, and without it std::sqrt keeps a branch to the
# libm call for negative arguments, which stops the pair loop's geometry pass from vectorizing.
target_compile_options(granular_engine PRIVATE -fno-math-errno $<$<CONFIG:Release>:-O3 -march=x86-64-v2>)
