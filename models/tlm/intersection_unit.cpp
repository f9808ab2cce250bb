#include "tlm/intersection_unit.h"

namespace rbsim::tlm {

void wire_unit(const UnitModules& m) {
  m.controller->subdivision.bind(m.subdivision->target);
  m.controller->cp_stack.bind(m.cp->target);
  m.controller->path_stack.bind(m.path->target);
  m.cp->memory.bind(m.memory->socket);
  m.path->memory.bind(m.memory->socket);
}

IntersectionUnit::IntersectionUnit(sc_core::sc_module_name name, const ArchParams& p,
                                   sc_core::sc_time clock_period)
    : sc_core::sc_module(name),
      subdivision("subdivision", p.subdivision, p.clock_mhz),
      control_point_stack("control_point_stack", p.control_point_stack, clock_period),
      path_stack("path_stack", p.path_stack, clock_period),
      offchip_memory("offchip_memory", p.offchip_memory, clock_period),
      controller("controller", p.controller, clock_period) {
  wire_unit(modules());
}

}  // namespace rbsim::tlm
