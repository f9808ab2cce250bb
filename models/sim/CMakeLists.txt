# Simulation infrastructure of the SystemC model: the unit base and its sockets, gem5-style
# statistics, busy traces, the direct-target helper.
rbsim_model_library(sim SOURCES unit.cpp stats.cpp busy_trace.cpp
  PUBLIC PkgConfig::SystemC rbsim::golden nlohmann_json::nlohmann_json)
