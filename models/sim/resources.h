// What a hardware module instantiates, for the area model (chip/area_energy.h): its
// functional units and its register storage. Every unit declares its own (a static
// resources() beside the module), so a change to a unit's datapath changes one place and
// the cost model sums what the modules declare instead of restating them.
#pragma once

namespace rbsim::sim {

struct Resources {
  double multipliers = 0, adders = 0, dividers = 0, comparators = 0;
  double register_numbers = 0;  // numbers of the run's storage width each
  double register_bits = 0;     // further register bits (digits, control)
};

}  // namespace rbsim::sim
