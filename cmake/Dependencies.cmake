# All dependencies come from Debian 12 packages (tools/install-deps).
find_package(PkgConfig REQUIRED)
# SystemC ships no CMake config file.
pkg_check_modules(SystemC REQUIRED IMPORTED_TARGET systemc)
find_package(glm REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)
# Frame outputs of `rbsim run`: frame.exr (custom AOV channels) and frame.png.
find_package(Imath REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(PNG REQUIRED)
if(RBSIM_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(RBSIM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()
# STEP and IGES B-rep files (models/scene/cad_reader): optional. Without OpenCASCADE a
# `step:` shape is an error saying so, and IGES files go through the entity-128 reader.
# The toolkits are found one by one: Debian's OpenCASCADEConfig.cmake marks its
# DataExchange module not found unless the visualization and OCAF packages are installed
# too (its targets reference TKV3d, TKCAF, ...), which rbsim does not use.
option(RBSIM_WITH_OCCT "Read STEP / IGES B-reps through OpenCASCADE when it is found" ON)
set(RBSIM_OCCT OFF)
if(RBSIM_WITH_OCCT)
  find_path(OCCT_INCLUDE_DIR STEPControl_Reader.hxx PATH_SUFFIXES opencascade)
  set(RBSIM_OCCT_LIBS)
  set(_occt_ok ${OCCT_INCLUDE_DIR})
  foreach(tk TKSTEP TKSTEPBase TKSTEPAttr TKSTEP209 TKIGES TKXSBase TKShHealing TKBool TKBO
             TKPrim TKTopAlgo TKGeomAlgo TKBRep TKGeomBase TKG3d TKG2d TKMath TKernel)
    find_library(OCCT_${tk}_LIBRARY ${tk})
    if(NOT OCCT_${tk}_LIBRARY)
      set(_occt_ok OFF)
    endif()
    list(APPEND RBSIM_OCCT_LIBS ${OCCT_${tk}_LIBRARY})
  endforeach()
  if(_occt_ok)
    set(RBSIM_OCCT ON)
  endif()
endif()
if(RBSIM_OCCT)
  message(STATUS "OpenCASCADE (${OCCT_INCLUDE_DIR}): STEP and IGES B-rep shapes enabled")
else()
  message(STATUS "OpenCASCADE not found: STEP and IGES B-rep shapes disabled")
endif()
