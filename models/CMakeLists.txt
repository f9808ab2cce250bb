# The layers, top first: a library includes only the layers below it (includes are written
# from models/: "golden/patch.h", "tlm/stacks/swap_stack.h") and links the same way. The
# README's layer table states the same folders in the same order with the same meanings,
# and tools/check-layers' LAYERS the same order; check-layers (ctest
# Layering.IncludesPointDown) checks the includes and that the three agree.
#
#   cmd/rbsim/               rbsim run, rays, sweep, datapath, demo, … (one cmd_*.cpp per
#                            subcommand)
#   models/sweep/            sweep files, points and their ids, local and Slurm executors,
#                            results and Pareto tables
#   models/chip/             the chip as the commands use it: the session that elaborates and
#                            runs the model, its trace engine (lt, at; architecture
#                            resolution), the area and energy model
#   models/render/           run configs, camera, Whitted renderer in tiles and wavefronts,
#                            frame runs in worker processes, report.json / stats.txt, frame
#                            outputs
#   models/tlm/              the processor of Fig. 7 as TLM-2.0 modules calling the golden
#                            kernels (docs/tlm.md), hardware only: top level (top,
#                            intersection unit, controller, host interface and driver)
#   models/tlm/subdivision/  Fig. 8: subdivision unit, bisecting units, box units, ray-box
#                            units, sorter
#   models/tlm/stacks/       Fig. 4's two stacks: swap stack base, control-point stack, path
#                            stack, off-chip memory
#   models/config/           the typed parameters of every module and their key table (arch
#                            files), technology files, the built-in configs/arch and
#                            configs/tech
#   models/engine/           the renderer's one interface to the ray-tracing hardware: a batch
#                            of rays in, hits and counters out (golden, lt or at behind it)
#   models/sim/              unit base class, stats groups and formula rules, busy traces,
#                            timing modes, direct target
#   models/scene/            scene YAML, CAD import (STEP/IGES, trims), the split to the chip's
#                            registers, settings registry (--set), ray CSV, host BVH and scene
#                            query
#   models/datapath/         the bisecting unit's operations scheduled on its multipliers and
#                            adders (Tables 1, 2) — see docs/datapath.md
#   models/golden/           the untimed reference of everything the chip computes: patches,
#                            evaluation, Oslo kernels, bisection, boxes, leaves, number formats,
#                            Figs. 3 and 4
#   (testbenches/, bench/ and fuzz/ on top of them all: tools/check-layers' rules)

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
