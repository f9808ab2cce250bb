# Settings registry, scene file and ray-file parsers, the CAD readers (OBJ free-form, IGES
# 128/124) and their shapes, the scene query (in-process).
rbsim_add_gtest(test_scene
  SOURCES test_settings.cpp test_scene.cpp test_obj.cpp test_iges.cpp test_cad_scene.cpp
  LIBS rbsim::scene)
