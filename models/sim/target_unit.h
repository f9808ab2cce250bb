// TargetUnit: a Unit that is the target of its own socket (DirectTarget), built from its
// parameters: the bisecting, box and ray-box units and the sorter of Fig. 8.
#pragma once

#include <systemc>

#include "sim/direct_target.h"
#include "sim/unit.h"

namespace rbsim::sim {

template <class Params>
class TargetUnit : public Unit, public DirectTarget {
 public:
  TargetUnit(sc_core::sc_module_name name, const Params& params, sc_core::sc_time clock_period)
      : Unit(name, clock_period), target("target"), params_(params) {
    target.bind(*this);
  }

  DirectTargetSocket target;

 protected:
  Params params_;
};

}  // namespace rbsim::sim
