# Testbenches: one folder per model folder (golden, datapath, scene, sim, tlm, render) plus
# cmd (the rbsim executable end to end) and stress (the numerical stress suite); one
# executable per area, every test discovered on its own (one process each, which the
# SystemC benches need: a process elaborates a model only once).
#   rbsim_add_gtest(NAME SOURCES a.cpp b.cpp LIBS rbsim::golden [LABEL unit|stress|cli]
#                   [SYSTEMC] [CLI])
#   (labels: unit, cli, stress, bad_input)
# SYSTEMC executables link SystemC and define sc_main (sc_gtest_main.cpp). CLI tests run the
# real executable (testbenches/common/cli_harness.h): RBSIM_EXE from ctest, else the path
# compiled in as RBSIM_EXE_DEFAULT. Every test sees RBSIM_SOURCE_DIR / RBSIM_BINARY_DIR, and
# XDG_CACHE_HOME=BUILD/test-cache.
function(rbsim_add_gtest name)
  cmake_parse_arguments(ARG "SYSTEMC;CLI" "LABEL" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  if(ARG_SYSTEMC)
    target_sources(${name} PRIVATE ${PROJECT_SOURCE_DIR}/testbenches/sc_gtest_main.cpp)
    target_link_libraries(${name} PRIVATE ${ARG_LIBS} PkgConfig::SystemC GTest::gtest rbsim::warnings)
  else()
    target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main rbsim::warnings)
  endif()
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/testbenches/common
    ${CMAKE_CURRENT_SOURCE_DIR})
  if(ARG_CLI)
    add_dependencies(${name} rbsim)
    target_compile_definitions(${name} PRIVATE RBSIM_EXE_DEFAULT="$<TARGET_FILE:rbsim>")
  endif()
  if(NOT ARG_LABEL)
    set(ARG_LABEL unit)
  endif()
  # The CAD cache (scene/cad_cache.h) of the tests is in the build folder, never the user's.
  gtest_discover_tests(${name} PROPERTIES LABELS ${ARG_LABEL}
    ENVIRONMENT "RBSIM_EXE=$<TARGET_FILE:rbsim>"
    ENVIRONMENT_MODIFICATION "XDG_CACHE_HOME=set:${PROJECT_BINARY_DIR}/test-cache"
    DISCOVERY_TIMEOUT 60)
  # A list-valued ENVIRONMENT does not survive gtest_discover_tests' PROPERTIES, so the
  # folders reach the tests as compile definitions.
  target_compile_definitions(${name} PRIVATE
    RBSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" RBSIM_BINARY_DIR="${PROJECT_BINARY_DIR}")
endfunction()

add_subdirectory(golden)
add_subdirectory(datapath)
add_subdirectory(scene)
add_subdirectory(sim)
add_subdirectory(tlm)
add_subdirectory(render)
add_subdirectory(cmd)
if(RBSIM_BUILD_STRESS)
  add_subdirectory(stress)
endif()
add_subdirectory(bad_input)
add_subdirectory(sweep)

# The layering (tools/check-layers): every include of models/, cmd/, bench/, fuzz/ and
# testbenches/ points down, and README, models/CMakeLists.txt and LAYERS state one order.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME Layering.IncludesPointDown
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/check-layers ${PROJECT_SOURCE_DIR})
set_tests_properties(Layering.IncludesPointDown PROPERTIES LABELS unit)
# The README and docs/ (tools/check-docs): every link resolves, the two indexes agree.
add_test(NAME Docs.LinksResolveAndIndexesAgree
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/check-docs ${PROJECT_SOURCE_DIR})
set_tests_properties(Docs.LinksResolveAndIndexesAgree PROPERTIES LABELS unit)
