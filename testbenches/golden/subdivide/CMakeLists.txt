# Evaluation and subdivision kernels (owner: subdivision).
rbsim_add_gtest(test_subdivide
  SOURCES test_evaluate.cpp test_subdivide.cpp test_fastpaths.cpp
  LIBS rbsim::golden)
