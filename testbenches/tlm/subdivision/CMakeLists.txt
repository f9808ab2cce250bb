# The subdivision unit of Fig. 8 and its units, one request at a time.
rbsim_add_gtest(test_tlm_subdivision SYSTEMC SOURCES test_units.cpp LIBS rbsim::chip)
target_include_directories(test_tlm_subdivision PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
