# Settings registry, scene and ray-file parsers, scene query (in-process).
rbsim_add_gtest(test_scene SOURCES test_settings.cpp test_scene.cpp LIBS rbsim::scene LABEL unit)
# The rbsim executable end to end on temporary files.
rbsim_add_gtest(test_cli SOURCES test_cli.cpp LABEL cli)
add_dependencies(test_cli rbsim)
target_include_directories(test_cli PRIVATE ${PROJECT_SOURCE_DIR}/testbenches/common)
# RBSIM_EXE comes from the environment under ctest; the compiled-in path lets the test
# binary also run on its own.
target_compile_definitions(test_cli PRIVATE RBSIM_EXE_DEFAULT="$<TARGET_FILE:rbsim>")
