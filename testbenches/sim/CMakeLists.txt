# Simulation infrastructure: statistics groups, formulas and their merge.
rbsim_add_gtest(test_sim SYSTEMC SOURCES test_stats.cpp LIBS rbsim::sim nlohmann_json::nlohmann_json)
