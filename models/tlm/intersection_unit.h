// IntersectionUnit: one copy of what `arch.intersection_units` replicates (Fig. 7 has one):
// a Controller with its SubdivisionUnit, ControlPointStack, PathStack and OffchipMemory.
// Top holds unit 0's modules itself (top.controller, top.subdivision, ... keep their
// names) and units 1..N-1 as IntersectionUnit modules (top.unit1.controller, ...); all
// share Top's HostDriver and HostInterface (one register bank per unit).
#pragma once

#include <systemc>

#include "tlm/arch_params.h"
#include "tlm/stacks/control_point_stack.h"
#include "tlm/controller.h"
#include "tlm/stacks/offchip_memory.h"
#include "tlm/stacks/path_stack.h"
#include "tlm/subdivision/subdivision_unit.h"

namespace rbsim::tlm {

// The modules of one intersection unit, wherever they live.
struct UnitModules {
  Controller* controller = nullptr;
  SubdivisionUnit* subdivision = nullptr;
  ControlPointStack* cp = nullptr;
  PathStack* path = nullptr;
  OffchipMemory* memory = nullptr;
};

// The binding of one unit: Controller -> SubdivisionUnit and both stacks, stacks -> memory.
void wire_unit(const UnitModules& m);

class IntersectionUnit : public sc_core::sc_module {
 public:
  IntersectionUnit(sc_core::sc_module_name name, const ArchParams& params,
                   sc_core::sc_time clock_period);

  SubdivisionUnit subdivision;
  ControlPointStack control_point_stack;
  PathStack path_stack;
  OffchipMemory offchip_memory;
  Controller controller;

  UnitModules modules() {
    return {&controller, &subdivision, &control_point_stack, &path_stack, &offchip_memory};
  }
};

}  // namespace rbsim::tlm
