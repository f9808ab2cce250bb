#include "tlm/intersection_unit.h"

namespace rbsim::tlm {

IntersectionUnit::IntersectionUnit(const ArchParams& p, sc_core::sc_time clock_period)
    : subdivision("subdivision", pe_unit_params(p.subdivision), clock_period),  // PE 0 of a pool
      control_point_stack("control_point_stack", p.control_point_stack, clock_period),
      path_stack("path_stack", p.path_stack, clock_period),
      offchip_memory("offchip_memory", p.offchip_memory, clock_period),
      controller("controller", p.controller, clock_period) {
  // Controller -> SubdivisionUnit and both stacks, stacks -> off-chip memory (Fig. 7).
  controller.subdivision.bind(subdivision.target);
  controller.cp_stack.bind(control_point_stack.target);
  controller.path_stack.bind(path_stack.target);
  control_point_stack.memory.bind(offchip_memory.socket);
  path_stack.memory.bind(offchip_memory.socket);
  if (p.subdivision.structure != SubdivisionStructure::stages) {
    pool = std::make_unique<SubdivisionPool>(
        p.subdivision.structure == SubdivisionStructure::tree ? "subdivision_tree" : "subdivision_pool", p,
        clock_period);
    // PE 0 (the tree's level-1 unit) is this unit's SubdivisionUnit, behind the Controller's
    // socket (idle while the pool runs: the Controller waits for it).
    pool->set_pe0([this](SubdivisionRequest& r, sc_core::sc_time& d) {
      sim::transport(controller.subdivision, r, d);
    });
    controller.set_pool(pool.get());
  }
}

}  // namespace rbsim::tlm
