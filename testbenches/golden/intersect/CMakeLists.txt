# Box / ray-box kernels and the subdivide-and-intersect algorithms (Figs. 3 and 4).
rbsim_add_gtest(test_intersect SOURCES test_box.cpp test_intersect.cpp test_allocation.cpp
  test_adaptive.cpp
  LIBS rbsim::golden)
# Accuracy against analytic intersections (sphere, cylinder, torus) and the teapot policies.
rbsim_add_gtest(test_accuracy SOURCES test_accuracy.cpp LIBS rbsim::golden)
# The leaf step against independent truths: depth sweeps, open rims, closed surfaces.
rbsim_add_gtest(test_leaf SOURCES test_leaf.cpp LIBS rbsim::golden)
target_include_directories(test_leaf PRIVATE ${PROJECT_SOURCE_DIR}/testbenches/common)
