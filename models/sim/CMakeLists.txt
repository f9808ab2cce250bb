# Simulation infrastructure of the SystemC model: the unit base and its sockets, gem5-style
# statistics, busy traces, the direct-target helper.
add_library(rbsim_sim STATIC unit.cpp stats.cpp busy_trace.cpp)
add_library(rbsim::sim ALIAS rbsim_sim)
target_include_directories(rbsim_sim PUBLIC ${PROJECT_SOURCE_DIR}/models)
target_link_libraries(rbsim_sim PUBLIC PkgConfig::SystemC rbsim::golden nlohmann_json::nlohmann_json
  PRIVATE rbsim::warnings)
