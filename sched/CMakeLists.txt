# The one planner (readiness and claim order): pure, below the store so that the store's atomic
# claim and `granular run`'s plan both use it.
add_library(granular_sched STATIC planner.cpp)
target_include_directories(granular_sched PUBLIC ${CMAKE_SOURCE_DIR})
