# SystemC TLM-2.0 model of the intersection processor (Fig. 7; the subdivision unit of
# Fig. 8 in subdivision/, the stacks with their off-chip swap in stacks/), the session that
# runs it, and its trace engine for the renderer (chip_engine).
# configs/arch/*.yaml and configs/tech/*.yaml are compiled in (cmake/EmbedConfigs.cmake), so
# a run finds its architecture and technology from any cwd.
rbsim_embed_configs(arch ${CMAKE_CURRENT_SOURCE_DIR}/arch_configs.cpp.in
  ${CMAKE_CURRENT_BINARY_DIR}/arch_configs.cpp)
rbsim_embed_tech_configs(${CMAKE_CURRENT_BINARY_DIR}/tech_configs.cpp)

rbsim_model_library(tlm
  SOURCES
    arch_params.cpp
    area_energy.cpp
    tech_params.cpp
    stacks/offchip_memory.cpp
    stacks/swap_stack.cpp
    stacks/control_point_stack.cpp
    stacks/path_stack.cpp
    subdivision/bisecting_unit.cpp
    subdivision/box_unit.cpp
    subdivision/ray_box_unit.cpp
    subdivision/sorter.cpp
    subdivision/subdivision_unit.cpp
    host_interface.cpp
    host_driver.cpp
    controller.cpp
    intersection_unit.cpp
    top.cpp
    chip_session.cpp
    chip_engine.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/arch_configs.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/tech_configs.cpp
  PUBLIC rbsim::sim rbsim::engine rbsim::datapath rbsim::scene rbsim::golden
         nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp)
