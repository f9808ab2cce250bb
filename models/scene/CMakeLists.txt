# Scene description, settings and ray files: the input side of every command.
add_library(rbsim_scene STATIC
  input_error.cpp
  resource_limits.cpp
  yaml_input.cpp
  settings.cpp
  scene.cpp
  query.cpp
  rays_csv.cpp
  output_file.cpp
  obj_reader.cpp
  iges_reader.cpp)
add_library(rbsim::scene ALIAS rbsim_scene)
target_include_directories(rbsim_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rbsim_scene PUBLIC rbsim::golden rbsim::bvh yaml-cpp fmt::fmt PRIVATE rbsim::warnings)
