// Timing of the midpoint de Casteljau bisection (skip.bezier) on the bisecting unit's
// adders; the reading of the paper's datapath is in docs/datapath.md ("Bézier fast path").
#include <algorithm>
#include <stdexcept>
#include <vector>

#include "datapath/schedule.h"

namespace rbsim::datapath {
namespace {

// Greedy list schedule of the triangles: each cycle, the ready midpoints issue in order of
// their row (a lower row has the longer path to the end), then curve and lane group, onto
// the free adders. Returns the cycle the last midpoint completes.
long schedule_triangles(int order, long curves, int groups, int adders, int latency,
                        bool pipelined) {
  const int k = order;
  const long per_curve = static_cast<long>(k) * (k - 1) / 2;
  const long total = per_curve * curves * groups;
  if (total == 0) return 0;
  // done[c][g][r][i]: completion cycle of row r (1..k-1), midpoint i, or -1.
  const auto index = [&](long c, int g, int r, int i) {
    return ((c * groups + g) * k + r) * k + i;
  };
  std::vector<long> done(static_cast<std::size_t>(curves * groups * k * k), -1);
  std::vector<long> adder_free(static_cast<std::size_t>(adders), 0);
  // Row 0 is the input: available at cycle 0.
  for (long c = 0; c < curves; ++c)
    for (int g = 0; g < groups; ++g)
      for (int i = 0; i < k; ++i) done[static_cast<std::size_t>(index(c, g, 0, i))] = 0;
  long issued = 0, finish = 0;
  for (long t = 0; issued < total; ++t) {
    int free = static_cast<int>(
        std::count_if(adder_free.begin(), adder_free.end(), [t](long f) { return f <= t; }));
    for (int r = 1; r < k && free > 0; ++r)
      for (long c = 0; c < curves && free > 0; ++c)
        for (int g = 0; g < groups && free > 0; ++g)
          for (int i = 0; i < k - r && free > 0; ++i) {
            long& d = done[static_cast<std::size_t>(index(c, g, r, i))];
            if (d >= 0) continue;
            const long a = done[static_cast<std::size_t>(index(c, g, r - 1, i))];
            const long b = done[static_cast<std::size_t>(index(c, g, r - 1, i + 1))];
            if (a < 0 || b < 0 || a > t || b > t) continue;
            const auto unit = std::find_if(adder_free.begin(), adder_free.end(),
                                           [t](long f) { return f <= t; });
            *unit = t + (pipelined ? 1 : latency);
            d = t + latency;
            finish = std::max(finish, d);
            --free;
            ++issued;
          }
  }
  return finish;
}

}  // namespace

BisectionTiming time_casteljau(const DatapathParams& p, int order, long curves,
                               long copied_points) {
  const DatapathParams r = resolve(p, order);
  if (curves < 0 || copied_points < 0)
    throw std::invalid_argument("curves and copied_points must be >= 0");
  const int groups = (r.coords + r.lanes - 1) / r.lanes;
  const int adders = unit_counts(r).adders;
  BisectionTiming t;
  t.new_points = curves * 2 * (order - 1);
  t.copied_points = copied_points;
  t.compute_cycles =
      schedule_triangles(order, curves, groups, adders, r.add_latency, r.pipelined);
  t.paper_steps = schedule_triangles(order, curves, groups, adders, 1, true);
  const long ops = curves * groups * static_cast<long>(order) * (order - 1) / 2;
  t.utilization = t.compute_cycles > 0
                      ? static_cast<double>(ops * (r.pipelined ? 1 : r.add_latency)) /
                            static_cast<double>(adders * t.compute_cycles)
                      : 0.0;
  t.copy_cycles = copied_points * r.move_cycles;
  t.cycles = t.compute_cycles + t.copy_cycles;
  t.microseconds = static_cast<double>(t.cycles) / r.clock_mhz;
  return t;
}

}  // namespace rbsim::datapath
