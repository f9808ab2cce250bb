# Datapath schedule of the bisecting unit (Tables 1 and 2). Plain C++: the SystemC
# BisectingUnit links it to time its bisections.
add_library(rbsim_datapath STATIC params.cpp dag.cpp schedule.cpp casteljau.cpp)
add_library(rbsim::datapath ALIAS rbsim_datapath)
target_include_directories(rbsim_datapath PUBLIC ${PROJECT_SOURCE_DIR}/models)
target_link_libraries(rbsim_datapath PUBLIC rbsim::options PRIVATE rbsim::warnings)
