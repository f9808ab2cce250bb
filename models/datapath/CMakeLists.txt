# Datapath schedule of the bisecting unit (Tables 1 and 2). Plain C++: the SystemC
# BisectingUnit links it to time its bisections.
rbsim_model_library(datapath SOURCES params.cpp dag.cpp schedule.cpp casteljau.cpp
  PUBLIC rbsim::options)
