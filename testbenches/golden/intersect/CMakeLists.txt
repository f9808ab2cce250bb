# Box / ray-box kernels and the subdivide-and-intersect algorithms (Figs. 3 and 4).
rbsim_add_gtest(test_intersect SOURCES test_box.cpp test_intersect.cpp test_allocation.cpp
  test_adaptive.cpp
  LIBS rbsim::golden)
# Accuracy against analytic intersections (sphere, cylinder, torus) and the teapot policies.
rbsim_add_gtest(test_accuracy SOURCES test_accuracy.cpp LIBS rbsim::golden)
