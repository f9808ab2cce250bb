# CAD geometry readers (OBJ free-form, IGES 128/124) and their scene shapes.
rbsim_add_gtest(test_geometry
  SOURCES test_obj.cpp test_iges.cpp test_cad_scene.cpp
  LIBS rbsim::scene
  LABEL unit)
# The same shapes through the rbsim executable (RBSIM_EXE under ctest; compiled-in path
# when the binary runs on its own).
rbsim_add_gtest(test_cad_cli SOURCES test_cad_cli.cpp LABEL cli)
add_dependencies(test_cad_cli rbsim)
target_include_directories(test_cad_cli PRIVATE ${PROJECT_SOURCE_DIR}/testbenches/common)
target_compile_definitions(test_cad_cli PRIVATE RBSIM_EXE_DEFAULT="$<TARGET_FILE:rbsim>")
