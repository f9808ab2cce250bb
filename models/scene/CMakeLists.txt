# Scene description, settings, ray files, CAD readers and the host BVH with the scene
# query: the input side of every command, and the host software in front of the chip.
add_library(rbsim_scene STATIC
  input_error.cpp
  settings.cpp
  bvh.cpp
  scene.cpp
  query.cpp
  rays_csv.cpp
  output_file.cpp
  obj_reader.cpp
  iges_reader.cpp)
add_library(rbsim::scene ALIAS rbsim_scene)
target_include_directories(rbsim_scene PUBLIC ${PROJECT_SOURCE_DIR}/models)
target_link_libraries(rbsim_scene PUBLIC rbsim::golden yaml-cpp fmt::fmt PRIVATE rbsim::warnings)
