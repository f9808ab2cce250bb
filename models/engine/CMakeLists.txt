# The renderer's one door to the ray-tracing hardware: TraceEngine (golden engine built in,
# the chip's lt/at engines registered by models/tlm), engine reports and their merge.
rbsim_model_library(engine SOURCES trace_engine.cpp
  PUBLIC rbsim::scene nlohmann_json::nlohmann_json)
