// PathStack (Fig. 7): pending subpatches stored as the path that produced them (Fig. 4,
// push_path): quadrant digits (2 bits each) relative to the nearest control-point entry,
// the subpatch's level, the stage counter pl, the adaptive-depth "declined" flag and the
// box entry t_near by which the subpatches were sorted. Entry size: ceil(2 * path_length /
// 8) digit bytes + 3 bytes (digit count with the declined flag in its top bit, depth,
// stage) + one number (t_near) in the datapath's format
// (EntryNumbers: the ray-box unit computes t_near in it). The golden slab test widens
// t_near by its rounding bound in double, so the entry holds it rounded down into the
// format: a lower bound still, so popping and pruning by it never drops a subpatch.
#pragma once

#include <cstdint>

#include "golden/intersect.h"
#include "golden/number.h"
#include "tlm/stacks/swap_stack.h"

namespace rbsim::tlm {

// The entry is the golden model's PathEntry (intersect.h). Throws std::invalid_argument for
// path_length outside 1..kMaxPathLength (the golden model's 64-bit digit word) or
// max_depth > 255 (the 8-bit depth field).
std::size_t path_entry_bytes(int path_length, int max_depth, const ArithFormat& format);
// t_near is written rounded down into `format` (path_entry_value).
void encode_path_entry(const PathEntry& entry, int path_length, const ArithFormat& format,
                       std::uint8_t* out);
PathEntry decode_path_entry(const std::uint8_t* in, int path_length, const ArithFormat& format);
// What an entry of `entry` decodes to (t_near rounded down into the format).
PathEntry path_entry_value(const PathEntry& entry, const ArithFormat& format);

// What the Controller sees of the path stack (its port's interface).
class PathStackIf : public virtual StackIf {
 public:
  // Sizes entries for a run's path_length, max_depth and format (stack must be empty).
  virtual void configure(int path_length, int max_depth, const ArithFormat& format) = 0;
  virtual int path_length() const = 0;
};

class PathStack : public SwapStack, public PathStackIf {
 public:
  static constexpr const char* kRole = "path_stack";
  PathStack(sc_core::sc_module_name name, const StackParams& params, sc_core::sc_time clock_period)
      : SwapStack(name, params, clock_period, kRole), target("target") {
    target.bind(*this);
  }
  sc_core::sc_export<PathStackIf> target;  // from the Controller
  void configure(int path_length, int max_depth, const ArithFormat& format) override;
  int path_length() const override { return path_length_; }
  const ArithFormat& format() const { return format_; }

 private:
  int path_length_ = 0;
  ArithFormat format_;
};

}  // namespace rbsim::tlm
