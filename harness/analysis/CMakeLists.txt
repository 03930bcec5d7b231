# Analytic models the simulation is validated against.
add_library(analysis STATIC src/grasp_friction.cpp)
target_include_directories(analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(analysis PRIVATE wabench_warnings)
