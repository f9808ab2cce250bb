# SystemC TLM model testbenches. Each TEST that elaborates a model builds one top module
# (a process elaborates only once; gtest_discover_tests runs each test in its own process).
rbsim_add_gtest(test_tlm_params SYSTEMC SOURCES test_stats.cpp test_arch_params.cpp
  LIBS rbsim::tlm nlohmann_json::nlohmann_json)
rbsim_add_gtest(test_tlm_stacks SYSTEMC SOURCES test_stacks.cpp LIBS rbsim::tlm)
rbsim_add_gtest(test_tlm_units SYSTEMC SOURCES test_units.cpp test_host.cpp LIBS rbsim::tlm)
rbsim_add_gtest(test_tlm_chip SYSTEMC SOURCES test_chip.cpp LIBS rbsim::tlm rbsim::scene nlohmann_json::nlohmann_json)
rbsim_add_gtest(test_tlm_formats SYSTEMC SOURCES test_entry_formats.cpp
  LIBS rbsim::tlm rbsim::scene nlohmann_json::nlohmann_json)
rbsim_add_gtest(test_tlm_at SYSTEMC SOURCES test_at.cpp LIBS rbsim::tlm rbsim::scene nlohmann_json::nlohmann_json)
# gtest_discover_tests passes only the first ENVIRONMENT entry: compile the source dir in.
foreach(t test_tlm_params test_tlm_chip test_tlm_at test_tlm_formats)
  target_compile_definitions(${t} PRIVATE RBSIM_SOURCE_DIR_FALLBACK="${PROJECT_SOURCE_DIR}")
endforeach()
# Not a test: the measurement quoted in docs/tlm.md.
add_executable(tlm_measure tlm_measure.cpp)
target_link_libraries(tlm_measure PRIVATE rbsim::tlm rbsim::scene rbsim::warnings)
target_compile_definitions(tlm_measure PRIVATE RBSIM_SOURCE_DIR_FALLBACK="${PROJECT_SOURCE_DIR}")
