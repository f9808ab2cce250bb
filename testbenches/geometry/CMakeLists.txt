# CAD geometry readers (OBJ free-form, IGES 128/124) and their scene shapes.
rbsim_add_gtest(test_geometry
  SOURCES test_obj.cpp test_iges.cpp test_cad_scene.cpp
  LIBS rbsim::scene
  LABEL unit)
# The same shapes through the rbsim executable (RBSIM_EXE under ctest; compiled-in path
# when the binary runs on its own).
rbsim_add_gtest(test_cad_cli SOURCES test_cad_cli.cpp LABEL cli)
add_dependencies(test_cad_cli rbsim)
target_include_directories(test_cad_cli PRIVATE ${PROJECT_SOURCE_DIR}/testbenches/common)
target_compile_definitions(test_cad_cli PRIVATE RBSIM_EXE_DEFAULT="$<TARGET_FILE:rbsim>")
# The host's split of patches to the chip's registers (arch.max_order, arch.max_net).
rbsim_add_gtest(test_chip_fit SOURCES test_chip_fit.cpp LIBS rbsim::scene LABEL unit)
# STEP / IGES B-reps through OpenCASCADE: import, trims against OCCT's classifier, errors.
if(RBSIM_OCCT)
  rbsim_add_gtest(test_step SOURCES test_step.cpp LIBS rbsim::scene ${RBSIM_OCCT_LIBS} LABEL unit)
  target_include_directories(test_step SYSTEM PRIVATE ${OCCT_INCLUDE_DIR})
endif()
if(RBSIM_OCCT)
  # A real model's hit mask against OpenCASCADE ray casting (label cad: seconds of OCCT).
  rbsim_add_gtest(test_cad_mask SOURCES test_cad_mask.cpp
    LIBS rbsim::host ${RBSIM_OCCT_LIBS} LABEL cad)
  target_include_directories(test_cad_mask SYSTEM PRIVATE ${OCCT_INCLUDE_DIR})
endif()
