# Design-space sweeps (rbsim sweep): the sweep file, its points resolved to run configs,
# the local and Slurm executors and the result tables. It sits above the renderer and the
# chip engine (it resolves points the way `rbsim run` does); nothing includes it.
add_library(rbsim_sweep STATIC
  sweep_file.cpp
  plan.cpp
  layout.cpp
  results.cpp
  executor.cpp)
add_library(rbsim::sweep ALIAS rbsim_sweep)
target_include_directories(rbsim_sweep PUBLIC ${PROJECT_SOURCE_DIR}/models)
target_link_libraries(rbsim_sweep PUBLIC rbsim::tlm rbsim::render rbsim::scene nlohmann_json::nlohmann_json
  PRIVATE OpenEXR::OpenEXR yaml-cpp fmt::fmt rbsim::warnings)
