# Testbenches: one executable per area, every test discovered on its own (one process
# each, which the SystemC benches need: a process elaborates a model only once).
#   rbsim_add_gtest(NAME SOURCES a.cpp b.cpp LIBS rbsim::golden [LABEL unit|stress|cli]
#                   [SYSTEMC])
# SYSTEMC executables link SystemC and must define sc_main (use sc_gtest_main.cpp).
function(rbsim_add_gtest name)
  cmake_parse_arguments(ARG "SYSTEMC" "LABEL" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  if(ARG_SYSTEMC)
    target_sources(${name} PRIVATE ${PROJECT_SOURCE_DIR}/testbenches/sc_gtest_main.cpp)
    target_link_libraries(${name} PRIVATE ${ARG_LIBS} PkgConfig::SystemC GTest::gtest rbsim::warnings)
  else()
    target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main rbsim::warnings)
  endif()
  if(NOT ARG_LABEL)
    set(ARG_LABEL unit)
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS ${ARG_LABEL}
    ENVIRONMENT "RBSIM_EXE=$<TARGET_FILE:rbsim>"
    DISCOVERY_TIMEOUT 60)
  # A list-valued ENVIRONMENT does not survive gtest_discover_tests' PROPERTIES, so the
  # folders reach the tests as compile definitions.
  target_compile_definitions(${name} PRIVATE
    RBSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" RBSIM_BINARY_DIR="${PROJECT_BINARY_DIR}")
endfunction()

add_subdirectory(golden)
add_subdirectory(cli)
add_subdirectory(datapath)
add_subdirectory(tlm)
add_subdirectory(geometry)
add_subdirectory(render)
add_subdirectory(stress)
add_subdirectory(chipcli)
add_subdirectory(sweep)
