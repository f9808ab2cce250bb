# Bisecting-unit datapath schedule: Tables 1 and 2, schedule invariants.
rbsim_add_gtest(test_datapath SOURCES test_tables.cpp test_schedule.cpp LIBS rbsim::datapath)
