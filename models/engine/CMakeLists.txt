# The renderer's one door to the ray-tracing hardware: TraceEngine (golden engine built in,
# the chip's lt/at engines registered by models/tlm), engine reports and their merge.
add_library(rbsim_engine STATIC trace_engine.cpp)
add_library(rbsim::engine ALIAS rbsim_engine)
target_include_directories(rbsim_engine PUBLIC ${PROJECT_SOURCE_DIR}/models)
target_link_libraries(rbsim_engine PUBLIC rbsim::scene nlohmann_json::nlohmann_json PRIVATE rbsim::warnings)
