add_subdirectory(golden)
add_subdirectory(host)
add_subdirectory(scene)
add_subdirectory(datapath)
if(NOT RBSIM_FUZZ)
  add_subdirectory(tlm)  # SystemC: not in the fuzz targets
endif()
