# The models, bottom layer first; every library includes only the layers below it
# (includes are written from models/: "golden/patch.h", "tlm/stacks/swap_stack.h"), which
# tools/check-layers checks (ctest Layering.IncludesPointDown):
#
#   golden, datapath   the math of the paper (Figs. 3-6) and the bisecting unit's schedule
#   scene              inputs: scene files, readers, settings, ray files, host BVH, query
#   engine             the trace-engine interface the renderer sees (golden engine)
#   sim                simulation infrastructure: units, stats, busy traces (SystemC)
#   tlm                the processor of Figs. 7 and 8 (SystemC TLM-2.0) and its engine
#   render             the renderer, frame runs and their reports
#   sweep              design-space sweeps: points as run configs checked by the chip's
#                      engine (render + tlm), executors, result tables
#   (cmd/rbsim on top: the executable)

# One library a layer: rbsim_<layer> (alias rbsim::<layer>), included from models/, the
# house warnings private. SOURCES, then PUBLIC and PRIVATE link libraries.
function(rbsim_model_library layer)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(rbsim_${layer} STATIC ${ARG_SOURCES})
  add_library(rbsim::${layer} ALIAS rbsim_${layer})
  target_include_directories(rbsim_${layer} PUBLIC ${PROJECT_SOURCE_DIR}/models)
  target_link_libraries(rbsim_${layer} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE} rbsim::warnings)
endfunction()

add_subdirectory(golden)
add_subdirectory(datapath)
add_subdirectory(scene)
add_subdirectory(engine)
add_subdirectory(config)  # no SystemC: the arch fuzz target links it
if(NOT RBSIM_FUZZ)  # SystemC: not in the fuzz targets
  add_subdirectory(sim)
  add_subdirectory(tlm)
endif()
add_subdirectory(render)
if(NOT RBSIM_FUZZ)  # the chip's session and engine; sweeps check points with it
  add_subdirectory(chip)
  add_subdirectory(sweep)
endif()
