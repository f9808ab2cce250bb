// BisectingUnit (Figs. 8-12): one bisection of a patch along u or v by the Oslo algorithm
// (Fig. 6 modified, or Fig. 5 classic), or, for a Bézier patch with skip.bezier, by
// midpoint de Casteljau on the CUs' adders. The arithmetic is the golden kernel
// (bisect_halves of subdivide.h); the latency is the datapath schedule of the configured
// computational units (models/datapath time_bisection, time_casteljau) for the new and
// copied control points the kernel reports, so both halves' cost emerges from the
// operations done. skip.polynomial schedules 3 coordinates instead of 4 (coords).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>


#include "config/arch_params.h"
#include "datapath/schedule.h"
#include "golden/subdivide.h"
#include "sim/resources.h"
#include "sim/target_unit.h"

namespace rbsim::tlm {

struct BisectRequest {
  BisectRequest() = default;
  BisectRequest(const RationalPatch* in_, bool along_u_, RationalPatch* low_, RationalPatch* high_)
      : in(in_), along_u(along_u_), low(low_), high(high_) {}
  const RationalPatch* in = nullptr;
  bool along_u = true;
  RationalPatch* low = nullptr;   // either half may be null (a restore needs one)
  RationalPatch* high = nullptr;
  SubdivisionWork work;     // out: the kernel's operation counts
  std::int64_t cycles = 0;  // out
  // FactorRemedy::stage_division: instead of a bisection, the postponed division R / f of
  // *in into *low (divide_factors) on this unit's divider (stage_division_cycles).
  bool stage_division = false;
  // A Bézier quadrant step's v bisections: the u bisection's path (bisect_halves).
  const KernelPath* known = nullptr;
};

class BisectingUnit : public sim::TargetUnit<BisectingUnitParams> {
 public:
  BisectingUnit(sc_core::sc_module_name name, const BisectingUnitParams& params,
                sc_core::sc_time clock_period);

  // Arithmetic of the run. Throws std::invalid_argument when it does not match the
  // hardware: a classic CU computes Fig. 5, the others Fig. 6 (the Bézier fast path runs on
  // any CU's adders).
  void configure(const SubdivisionOptions& options);
  // The check configure makes, usable before elaboration; `who` prefixes the message.
  static void check_options(const BisectingUnitParams& params, const SubdivisionOptions& options,
                            const std::string& who);
  // What one unit instantiates (Figs. 9-12): the functional units of every CU, each
  // `lanes` wide (a lane computes one coordinate of R), the final divider when division is
  // not postponed, and the register field of max_order slots (R_i's 4 coordinates, f_i
  // beside them when division is postponed, Fig. 6).
  static sim::Resources resources(const BisectingUnitParams& params, int max_order,
                                  bool postponed_division);
  const SubdivisionOptions& options() const { return options_; }
  // Cycles of a stage division of `points` control points: one division per coordinate
  // lane (4 per point, ceil(4 / lanes) passes of the unit's `lanes` dividers), of
  // div_latency each, issued every cycle when pipelined, else one after the other.
  std::int64_t stage_division_cycles(long points) const;

 private:
  void b_transport(::tlm::tlm_generic_payload& trans, sc_core::sc_time& delay) override;
  void stage_divide(BisectRequest& r, sc_core::sc_time& delay);

  SubdivisionOptions options_;
  datapath::BisectionTimer& timer(int order, int coords);
  std::int64_t pick(const datapath::BisectionTiming& t) const;

  // by (order, coords): the thread's shared timers (datapath::shared_timer)
  std::map<std::pair<int, int>, datapath::BisectionTimer*> timers_;
  // One bisection's cycles and what the skips saved, by its shape: a frame repeats a few
  // shapes, so one lookup here replaces the map lookups (three per bisection with both
  // skips).
  struct Shape {
    bool bezier = false, polynomial = false;
    int order = 0;
    long curves = 0, new_points = 0, copied = 0;
    // One integer (0: too large to memoize): comparing the fields one by one made the
    // compiler merge narrow stores into a wide load, a store-forwarding stall.
    std::uint64_t key() const {
      constexpr long kField = 1L << 16;
      if (order < 0 || order >= 64 || static_cast<unsigned long>(curves) >= kField ||
          static_cast<unsigned long>(new_points) >= kField ||
          static_cast<unsigned long>(copied) >= kField)
        return 0;
      return 1u | (bezier ? 2u : 0u) | (polynomial ? 4u : 0u) |
             static_cast<std::uint64_t>(order) << 3 | static_cast<std::uint64_t>(curves) << 9 |
             static_cast<std::uint64_t>(new_points) << 25 |
             static_cast<std::uint64_t>(copied) << 41;
    }
  };
  struct ShapeCycles {
    std::int64_t cycles = 0, bezier_saved = 0, polynomial_saved = 0;
  };
  struct CycleMemo {
    std::uint64_t key = 0;  // 0: empty
    ShapeCycles value;
  };
  std::array<CycleMemo, 64> memo_{};
  // Inline: a hit is a few instructions, every bisection asks (perf: ~2 % of an lt frame
  // as a call); a miss computes the schedules (shape_cycles_miss).
  const ShapeCycles& shape_cycles(const Shape& shape) {
    const std::uint64_t key = shape.key();
    CycleMemo& m = memo_[(key ^ (key >> 9) ^ (key >> 25) ^ (key >> 41)) % memo_.size()];
    if (key != 0 && m.key == key) return m.value;
    return shape_cycles_miss(shape, key, m);
  }
  const ShapeCycles& shape_cycles_miss(const Shape& shape, std::uint64_t key, CycleMemo& slot);
  // One bisection's cycles by the datapath schedule: Oslo (a, b: new and copied points) or
  // de Casteljau (a: curves, b: copied points).
  std::int64_t schedule_cycles(bool casteljau, int order, long a, long b, int coords);

  sim::stats::Scalar new_points_{stats_, "new_points", "count", "control points computed"};
  sim::stats::Scalar copied_points_{stats_, "copied_points", "count", "control points copied"};
  sim::stats::Scalar multiplies_{stats_, "multiplies", "count", "multiplications (kernel count)"};
  sim::stats::Scalar adds_{stats_, "adds", "count", "additions and subtractions (kernel count)"};
  sim::stats::Scalar divides_{stats_, "divides", "count", "divisions (kernel count)"};
  sim::stats::Scalar polynomial_{stats_, "polynomial_bisections", "count",
                            "bisections on the 3-lane polynomial path (skip.polynomial)"};
  sim::stats::Scalar polynomial_saved_{stats_, "polynomial_cycles_saved", "cycle",
                                  "cycles the 4-lane schedule would have taken more"};
  sim::stats::Scalar bezier_{stats_, "bezier_bisections", "count",
                        "bisections by midpoint de Casteljau (skip.bezier)"};
  sim::stats::Scalar bezier_saved_{stats_, "bezier_cycles_saved", "cycle",
                              "cycles the Oslo schedule would have taken more"};
  sim::stats::Scalar stage_divisions_{stats_, "stage_divisions", "count",
                                 "postponed divisions at stage boundaries (remedy stage_division)"};
  sim::stats::Scalar stage_division_cycles_{stats_, "stage_division_cycles", "cycle",
                                       "cycles of those divisions (also in busy_cycles)"};
  sim::stats::ArithCounts arith_{stats_};
};

}  // namespace rbsim::tlm
