# A physics-free plant for controller tests and the demo (the Bullet world replaces it for trials).
add_library(rigid_plant STATIC src/rigid_plant.cpp)
target_include_directories(rigid_plant PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rigid_plant PUBLIC controller PRIVATE wabench_warnings)
