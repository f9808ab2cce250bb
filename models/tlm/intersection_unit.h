// IntersectionUnit: one copy of what `arch.intersection_units` replicates (Fig. 7 has one):
// a Controller with its SubdivisionUnit, ControlPointStack, PathStack and OffchipMemory,
// wired to each other. Not a module itself: its modules are children of whatever module
// constructs it, so Top builds unit 0 in its own scope (top.controller, top.subdivision,
// ...) and units 1..N-1 inside a UnitScope each (top.unit1.controller, ...). All share
// Top's HostDriver and HostInterface (one register bank per unit).
#pragma once

#include <memory>

#include <systemc>

#include "config/arch_params.h"
#include "tlm/controller.h"
#include "tlm/stacks/control_point_stack.h"
#include "tlm/stacks/offchip_memory.h"
#include "tlm/stacks/path_stack.h"
#include "tlm/subdivision/subdivision_pool.h"
#include "tlm/subdivision/subdivision_unit.h"

namespace rbsim::tlm {

struct IntersectionUnit {
  IntersectionUnit(const ArchParams& params, sc_core::sc_time clock_period);

  SubdivisionUnit subdivision;
  ControlPointStack control_point_stack;
  PathStack path_stack;
  OffchipMemory offchip_memory;
  Controller controller;
  // arch.subdivision.structure pool: PEs 1..P-1 and the shared queue (PE 0 is `subdivision`);
  // tree: the tree's subdivision units but level 1's (`subdivision`) and its re-feed queue.
  std::unique_ptr<SubdivisionPool> pool;
};

// The named scope (top.unitI) of intersection unit I >= 1.
class UnitScope : public sc_core::sc_module {
 public:
  UnitScope(sc_core::sc_module_name name, const ArchParams& params, sc_core::sc_time clock_period)
      : sc_core::sc_module(name), unit(params, clock_period) {}
  IntersectionUnit unit;
};

}  // namespace rbsim::tlm
