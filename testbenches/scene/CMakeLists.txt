# Settings registry, scene file and ray-file parsers, the CAD readers (OBJ free-form, IGES
# 128/124) and their shapes, the scene query (in-process).
rbsim_add_gtest(test_scene
  SOURCES test_settings.cpp test_scene.cpp test_obj.cpp test_iges.cpp test_cad_scene.cpp
  LIBS rbsim::scene)
# The IGES lens swept over max_depth against OpenCASCADE's line/surface intersection; not
# built where OCCT is not installed (tools/install-deps installs it).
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
