# SystemC TLM-2.0 model of the intersection processor: hardware modules only (Fig. 7 at the
# top level; the subdivision unit of Fig. 8 in subdivision/, the stacks with their off-chip
# swap in stacks/). Their parameters are models/config's; the session that runs them and
# its trace engine are models/chip's.

rbsim_model_library(tlm
  SOURCES
    stacks/offchip_memory.cpp
    stacks/swap_stack.cpp
    stacks/control_point_stack.cpp
    stacks/path_stack.cpp
    subdivision/bisecting_unit.cpp
    subdivision/box_unit.cpp
    subdivision/ray_box_unit.cpp
    subdivision/sorter.cpp
    subdivision/subdivision_unit.cpp
    subdivision/subdivision_pool.cpp
    subdivision/unit_arbiter.cpp
    host_interface.cpp
    host_driver.cpp
    controller.cpp
    intersection_unit.cpp
    top.cpp
  PUBLIC rbsim::config rbsim::sim rbsim::engine rbsim::datapath rbsim::scene rbsim::golden
         nlohmann_json::nlohmann_json)
