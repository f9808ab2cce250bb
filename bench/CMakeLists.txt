# Google Benchmark binaries (never run by ctest: timings are not assertions).
add_executable(bench_intersect bench_intersect.cpp)
target_link_libraries(bench_intersect PRIVATE rbsim::golden benchmark::benchmark rbsim::warnings)
# Golden vs the SystemC chip on the same teapot rays (tools/bench-chip runs lt and at).
add_executable(bench_chip bench_chip.cpp)
target_link_libraries(bench_chip PRIVATE rbsim::chip benchmark::benchmark rbsim::warnings)
# testbenches/tlm/ray_grid.h: the ray batch shared with the whole-chip testbenches.
target_include_directories(bench_chip PRIVATE ${PROJECT_SOURCE_DIR}/testbenches/tlm)
add_subdirectory(embree)
# Scene load + host BVH build + one frame against patch count (tools/bench-scene).
add_executable(bench_scene bench_scene.cpp)
target_link_libraries(bench_scene PRIVATE rbsim::scene rbsim::warnings)
# A run config's hit mask against OpenCASCADE ray casting of its CAD model (full size).
if(RBSIM_OCCT)
  add_executable(cad_mask cad_mask.cpp)
  target_link_libraries(cad_mask PRIVATE rbsim::render ${RBSIM_OCCT_LIBS} rbsim::warnings)
  target_include_directories(cad_mask PRIVATE ${PROJECT_SOURCE_DIR}/testbenches/scene)
  target_include_directories(cad_mask SYSTEM PRIVATE ${OCCT_INCLUDE_DIR})
endif()
