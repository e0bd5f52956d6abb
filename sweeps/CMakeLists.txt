# Campaign logic: sweep spec -> runs, plan and runners, convergence policy, fits, crossovers.
file(GLOB_RECURSE SWEEPS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(granular_sweeps STATIC ${SWEEPS_SOURCES})
target_include_directories(granular_sweeps PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(granular_sweeps PUBLIC granular_engine granular_store Eigen3::Eigen
                      nlohmann_json::nlohmann_json Threads::Threads)
