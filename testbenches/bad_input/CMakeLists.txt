# Hostile input (label bad_input): the executable end to end, and the pieces in process.
rbsim_add_gtest(test_bad_input_cli CLI SOURCES test_bad_input_cli.cpp LABEL bad_input)
rbsim_add_gtest(test_bad_input_units SOURCES test_bad_input_units.cpp LIBS rbsim::scene
  LABEL bad_input)
rbsim_add_gtest(test_bad_cad SOURCES test_bad_cad.cpp LIBS rbsim::scene LABEL bad_input)
