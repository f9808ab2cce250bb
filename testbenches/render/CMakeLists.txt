# Renderer, camera, run configs, multi-process merge pieces, skips and the reference-image
# regression (in-process).
rbsim_add_gtest(test_render SOURCES test_camera_bvh.cpp test_shading.cpp test_run_config.cpp
  test_frame_run.cpp test_reference.cpp test_skips.cpp test_counter_table.cpp
  LIBS rbsim::render)
