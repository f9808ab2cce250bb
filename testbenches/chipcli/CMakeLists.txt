# The chip behind the commands (chipcli): ChipSession batches, ChipEngine, arch resolution
# in process (SystemC: one session per test process), and rbsim rays/run end to end.
rbsim_add_gtest(test_chip_session SYSTEMC SOURCES test_chip_session.cpp
  LIBS rbsim::chip nlohmann_json::nlohmann_json LABEL unit)
rbsim_add_gtest(test_chipcli SOURCES test_chipcli.cpp
  LIBS OpenEXR::OpenEXR nlohmann_json::nlohmann_json LABEL cli)
add_dependencies(test_chipcli rbsim)
target_include_directories(test_chipcli PRIVATE ${PROJECT_SOURCE_DIR}/testbenches/common)
target_compile_definitions(test_chipcli PRIVATE RBSIM_EXE_DEFAULT="$<TARGET_FILE:rbsim>")
rbsim_add_gtest(test_idle_units SOURCES test_idle_units.cpp
  LIBS nlohmann_json::nlohmann_json LABEL cli)
add_dependencies(test_idle_units rbsim)
target_include_directories(test_idle_units PRIVATE ${PROJECT_SOURCE_DIR}/testbenches/common)
target_compile_definitions(test_idle_units PRIVATE RBSIM_EXE_DEFAULT="$<TARGET_FILE:rbsim>")
