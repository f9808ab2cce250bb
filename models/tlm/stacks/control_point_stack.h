// ControlPointStack (Fig. 7): full subpatches pushed every path_length levels by the
// subdivision in stages (Fig. 4, push_cp). An entry is the subpatch's byte image; its size
// follows from the root patch's orders and counts and the number format, since a bisection
// never gives a half more control points or knots than its parent:
//   header 10 bytes (order_u, order_v, count_u, count_v, depth as 16-bit fields; the
//   depth field's top bit says whether the factors slot holds factors: the root patch
//   has none, which means all ones, and must come back that way)
//   + (count_u + order_u + count_v + order_v) knots, 8 bytes (binary64) each in every format
//   + 4 * count_u * count_v homogeneous coordinates
//   + count_u * count_v postponed-division factors (Fig. 6, only when postponing)
// coordinates and factors in the format's bytes (EntryNumbers: fp64 8, fp32 4, fixed
// ceil((int_bits + frac_bits + 1) / 8)). Knots stay binary64: they are control data the
// golden algorithm computes in double (bisection midpoints, exact dyadic values to depth
// ~50) and the kernels round on load; in fp32 the midpoints of a subpatch below depth 23
// would merge (2^-24 of the domain), and the stress suite runs fp32 with a remedy to depth >= 24.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "golden/number.h"
#include "golden/patch.h"
#include "tlm/stacks/swap_stack.h"

namespace rbsim::tlm {

constexpr std::size_t kCpKnotBytes = 8;

std::size_t cp_entry_bytes(const RationalPatch& root, bool with_factors,
                           const ArithFormat& format);
// Writes `patch` into `entry` (resized to entry_bytes, unused tail zeroed), coordinates and
// factors rounded to nearest into the format (lossless for values the format's kernels
// computed). Throws std::logic_error when the patch does not fit.
// `depth` is the subpatch's level below the root (Fig. 4: the entry's base depth).
void encode_cp_entry(const RationalPatch& patch, int depth, bool with_factors,
                     const ArithFormat& format, std::size_t entry_bytes,
                     std::vector<std::uint8_t>& entry);
// The checks of encode_cp_entry alone (std::logic_error when the patch does not fit), and
// the encoding into `entry_bytes` bytes at `entry` without them: the Controller checks,
// then encodes straight into the stack's new top entry (SwapStack::push_slot).
void check_cp_entry(const RationalPatch& patch, int depth, bool with_factors,
                    const ArithFormat& format, std::size_t entry_bytes);
void encode_cp_entry(const RationalPatch& patch, int depth, bool with_factors,
                     const ArithFormat& format, std::size_t entry_bytes, std::uint8_t* entry);
// Whether `entry` decodes to `value` bit for bit (decode_cp_entry compared with value,
// without building the patch; the entry's depth is not compared).
bool cp_entry_holds(const std::uint8_t* entry, bool with_factors, const ArithFormat& format,
                    const RationalPatch& value);
// Returns the depth.
int decode_cp_entry(const std::uint8_t* entry, bool with_factors, const ArithFormat& format,
                    RationalPatch& patch);
// What an entry of `patch` decodes to: coordinates and factors rounded into the format,
// knots unchanged (the Controller compares a popped entry against this).
RationalPatch cp_entry_value(const RationalPatch& patch, bool with_factors,
                             const ArithFormat& format);

// What the Controller sees of the control-point stack (its port's interface).
class ControlPointStackIf : public virtual StackIf {
 public:
  // Sizes entries for subpatches of `root` in `format` (stack must be empty).
  virtual void configure(const RationalPatch& root, bool with_factors,
                         const ArithFormat& format) = 0;
  virtual bool with_factors() const = 0;
  // arch.control_point_stack.spill recompute / preorder (the path-only spill): whether the
  // top entry was dropped; the caller then rebuilds it, and the dropped entries below it,
  // from the root patch along their paths (Controller::TimedUnits::rebuild_cp_top).
  virtual bool top_dropped() const = 0;
  virtual CpSpill spill() const = 0;
  // How many of the rebuilt entries (the top-most) the chip takes back (preorder none).
  virtual std::size_t rebuild_room() const = 0;
  // Takes back the next rebuilt entry, the lowest first: its slot, which the caller writes.
  virtual std::uint8_t* rebuilt_slot() = 0;
  // One rebuild of the top entry: a miss; its restores (two bisections each), stage
  // divisions and cycles, which the caller waited (stall cycles).
  virtual void count_rebuild(std::int64_t subdivisions, std::int64_t divisions,
                             std::int64_t cycles) = 0;
};

class ControlPointStack : public SwapStack, public ControlPointStackIf {
 public:
  static constexpr const char* kRole = "control_point_stack";
  ControlPointStack(sc_core::sc_module_name name, const StackParams& params,
                    sc_core::sc_time clock_period);
  sc_core::sc_export<ControlPointStackIf> target;  // from the Controller
  void configure(const RationalPatch& root, bool with_factors, const ArithFormat& format) override;
  bool with_factors() const override { return with_factors_; }
  const ArithFormat& format() const { return format_; }
  bool top_dropped() const override { return SwapStack::top_dropped(); }
  CpSpill spill() const override { return params().spill; }
  std::size_t rebuild_room() const override { return SwapStack::rebuild_room(); }
  std::uint8_t* rebuilt_slot() override { return SwapStack::rebuilt_slot(); }
  void count_rebuild(std::int64_t subdivisions, std::int64_t divisions,
                     std::int64_t cycles) override;

 private:
  bool with_factors_ = false;
  ArithFormat format_;
  // Only with spill recompute or preorder (the default's statistics stay as they were).
  std::optional<sim::stats::Scalar> rebuilds_, recomputed_subdivisions_,
      recomputed_divisions_, recompute_cycles_;
};

}  // namespace rbsim::tlm
