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
# The lens swept over max_depth against OpenCASCADE's line/surface intersection; skipped
# (not built) where OCCT is not installed.
find_package(OpenCASCADE CONFIG QUIET COMPONENTS FoundationClasses ModelingData ModelingAlgorithms)
if(OpenCASCADE_FOUND)
  rbsim_add_gtest(test_lens_depth SOURCES test_lens_depth.cpp
    LIBS rbsim::scene TKGeomAlgo TKGeomBase TKG3d TKMath TKernel)
  target_include_directories(test_lens_depth SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR})
  target_include_directories(test_lens_depth PRIVATE ${PROJECT_SOURCE_DIR}/testbenches/common
    ${PROJECT_SOURCE_DIR}/testbenches/golden/intersect)
else()
  message(STATUS "OpenCASCADE not found: test_lens_depth is not built")
endif()
