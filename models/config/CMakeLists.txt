# The chip's configuration: the architecture (arch_params: the typed parameters of every
# module and their key table) and technology (tech_params) files, and the built-in
# configs/arch/*.yaml and configs/tech/*.yaml compiled in (cmake/EmbedConfigs.cmake), so a
# run finds its architecture and technology from any cwd. No SystemC: the fuzz targets link it.
rbsim_embed_configs(arch ${CMAKE_CURRENT_SOURCE_DIR}/arch_configs.cpp.in
  ${CMAKE_CURRENT_BINARY_DIR}/arch_configs.cpp)
rbsim_embed_tech_configs(${CMAKE_CURRENT_BINARY_DIR}/tech_configs.cpp)

rbsim_model_library(config
  SOURCES
    arch_params.cpp
    tech_params.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/arch_configs.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/tech_configs.cpp
  PUBLIC rbsim::datapath rbsim::scene rbsim::golden nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp)
