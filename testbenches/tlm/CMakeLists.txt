# SystemC TLM model testbenches, mirroring models/tlm (subdivision/, stacks/, the top
# level). Each TEST that elaborates a model builds one top module (a process elaborates
# only once; gtest_discover_tests runs each test in its own process).
add_subdirectory(subdivision)
add_subdirectory(stacks)
rbsim_add_gtest(test_tlm_params SYSTEMC SOURCES test_arch_params.cpp
  LIBS rbsim::chip nlohmann_json::nlohmann_json)
# The area and energy model as a function, and tech files (area_energy.h).
rbsim_add_gtest(test_area_energy SYSTEMC SOURCES test_area_energy.cpp
  LIBS rbsim::chip nlohmann_json::nlohmann_json)
rbsim_add_gtest(test_tlm_host SYSTEMC SOURCES test_host.cpp LIBS rbsim::chip)
rbsim_add_gtest(test_tlm_chip SYSTEMC SOURCES test_chip.cpp LIBS rbsim::chip nlohmann_json::nlohmann_json)
rbsim_add_gtest(test_tlm_at SYSTEMC SOURCES test_at.cpp LIBS rbsim::chip nlohmann_json::nlohmann_json)
rbsim_add_gtest(test_tlm_cp_rebuild SYSTEMC SOURCES test_cp_rebuild.cpp
                LIBS rbsim::chip nlohmann_json::nlohmann_json)
# Shared box / ray-box units and the patch cache against the golden model.
rbsim_add_gtest(test_tlm_sharing SYSTEMC SOURCES test_sharing.cpp
  LIBS rbsim::chip nlohmann_json::nlohmann_json)
# arch.dispatch static | dynamic: golden hits, LT = AT, skewed frames.
rbsim_add_gtest(test_tlm_dispatch SYSTEMC SOURCES test_dispatch.cpp
  LIBS rbsim::chip nlohmann_json::nlohmann_json)
# arch.subdivision.structure pool (issue 22): golden hits, LT vs AT, the full queue.
rbsim_add_gtest(test_tlm_pool SYSTEMC SOURCES test_pool.cpp
  LIBS rbsim::chip nlohmann_json::nlohmann_json)
# ChipSession batches, ChipEngine and arch resolution in process.
rbsim_add_gtest(test_chip_session SYSTEMC SOURCES test_chip_session.cpp
  LIBS rbsim::chip nlohmann_json::nlohmann_json)
# Not a test: the measurement quoted in docs/tlm.md.
add_executable(tlm_measure tlm_measure.cpp)
target_link_libraries(tlm_measure PRIVATE rbsim::chip rbsim::warnings)
target_include_directories(tlm_measure PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(tlm_measure PRIVATE RBSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
