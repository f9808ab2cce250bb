# Hostile input (label bad_input): the executable end to end, and the pieces in process.
rbsim_add_gtest(test_bad_input_cli SOURCES test_bad_input_cli.cpp LABEL bad_input)
add_dependencies(test_bad_input_cli rbsim)
target_include_directories(test_bad_input_cli PRIVATE ${PROJECT_SOURCE_DIR}/testbenches/common)
target_compile_definitions(test_bad_input_cli PRIVATE RBSIM_EXE_DEFAULT="$<TARGET_FILE:rbsim>")
rbsim_add_gtest(test_bad_input_units SOURCES test_bad_input_units.cpp LIBS rbsim::scene
  LABEL bad_input)
target_include_directories(test_bad_input_units PRIVATE ${PROJECT_SOURCE_DIR}/testbenches/common)
