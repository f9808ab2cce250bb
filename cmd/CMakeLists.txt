add_executable(rbsim
  rbsim/main.cpp
  rbsim/cmd_rays.cpp
  rbsim/cmd_demo.cpp
  rbsim/cmd_datapath.cpp
  rbsim/cmd_run.cpp)
target_link_libraries(rbsim PRIVATE rbsim::tlm rbsim::render rbsim::engine rbsim::scene rbsim::datapath rbsim::golden PkgConfig::SystemC CLI11::CLI11
  nlohmann_json::nlohmann_json fmt::fmt rbsim::warnings)
set_target_properties(rbsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
