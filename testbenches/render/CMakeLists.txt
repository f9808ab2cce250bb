# Renderer, host BVH, run configs, multi-process merge pieces and the reference-image
# regression (in-process).
rbsim_add_gtest(test_render SOURCES test_camera_bvh.cpp test_shading.cpp test_run_config.cpp
  test_frame_run.cpp test_reference.cpp test_skips.cpp
  LIBS rbsim::host LABEL unit)
target_include_directories(test_render PRIVATE ${PROJECT_SOURCE_DIR}/testbenches/common)
# `rbsim run` end to end at 64x48 into a temporary folder; reads frame.exr and frame.png
# back; --jobs identity and Ctrl-C (SIGINT) partial frames.
rbsim_add_gtest(test_run_cli SOURCES test_run_cli.cpp
  LIBS OpenEXR::OpenEXR PNG::PNG nlohmann_json::nlohmann_json LABEL cli)
add_dependencies(test_run_cli rbsim)
target_include_directories(test_run_cli PRIVATE ${PROJECT_SOURCE_DIR}/testbenches/common)
target_compile_definitions(test_run_cli PRIVATE RBSIM_EXE_DEFAULT="$<TARGET_FILE:rbsim>")
