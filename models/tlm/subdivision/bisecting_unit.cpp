#include "tlm/subdivision/bisecting_unit.h"

#include <algorithm>
#include <atomic>
#include <stdexcept>
#include <string>

namespace rbsim::tlm {

BisectingUnit::BisectingUnit(sc_core::sc_module_name name, const BisectingUnitParams& params,
                             sc_core::sc_time clock_period)
    : TargetUnit(name, params, clock_period) {
  // The schedule reports microseconds too (rbsim datapath); the chip times in cycles.
  params_.datapath.clock_mhz = 1e-6 / clock_period.to_seconds();
  // Until configured: the arithmetic this unit's CU computes, division not postponed.
  options_.oslo = params_.datapath.unit == datapath::UnitKind::classic ? OsloVariant::classic
                                                                        : OsloVariant::modified;
  params_.datapath.postponed_division = false;
}

sim::Resources BisectingUnit::resources(const BisectingUnitParams& params, int max_order,
                                       bool postponed_division) {
  datapath::DatapathParams dp = params.datapath;
  dp.postponed_division = postponed_division;
  const datapath::DatapathParams resolved = datapath::resolve(dp, max_order);
  sim::Resources r;
  for (const datapath::FuPool& pool : datapath::fu_pools(resolved)) {
    const double count =
        pool.count * (pool.kind == datapath::FuKind::comparator ? 1 : resolved.lanes);
    switch (pool.kind) {
      case datapath::FuKind::multiplier: r.multipliers += count; break;
      case datapath::FuKind::adder: r.adders += count; break;
      case datapath::FuKind::divider: r.dividers += count; break;
      case datapath::FuKind::comparator: r.comparators += count; break;
      case datapath::FuKind::port: break;  // wiring, no arithmetic
    }
  }
  r.register_numbers =
      static_cast<double>(resolved.register_fields) * max_order * (4 + (postponed_division ? 1 : 0));
  return r;
}

void BisectingUnit::check_options(const BisectingUnitParams& params,
                                  const SubdivisionOptions& options, const std::string& who) {
  const bool classic_cu = params.datapath.unit == datapath::UnitKind::classic;
  if (classic_cu != (options.oslo == OsloVariant::classic))
    throw std::invalid_argument(
        who + ": the " + datapath::to_string(params.datapath.unit) +
        " computational unit computes the " + (classic_cu ? "classic" : "modified") +
        " Oslo algorithm; set the subdivision's oslo variant to match");
}

void BisectingUnit::configure(const SubdivisionOptions& options) {
  check_options(params_, options, name());
  options_ = options;
  arith_.watch(options.arith);
  const bool postpone = options.oslo == OsloVariant::modified && options.postpone_division;
  if (postpone != params_.datapath.postponed_division) {
    params_.datapath.postponed_division = postpone;
    timers_.clear();
    memo_ = {};
  }
}

datapath::BisectionTimer& BisectingUnit::timer(int order, int coords) {
  const auto key = std::make_pair(order, coords);
  auto it = timers_.find(key);
  if (it == timers_.end()) {
    datapath::DatapathParams p = params_.datapath;
    p.coords = coords;
    it = timers_.emplace(key, &datapath::shared_timer(p, order)).first;
  }
  return *it->second;
}

std::int64_t BisectingUnit::pick(const datapath::BisectionTiming& t) const {
  return params_.accounting == datapath::Accounting::cycles ? t.cycles
                                                            : t.paper_steps + t.copy_cycles;
}

std::int64_t BisectingUnit::schedule_cycles(bool casteljau, int order, long a, long b,
                                            int coords) {
  datapath::BisectionTimer& t = timer(order, coords);
  return pick(casteljau ? t.casteljau(a, b) : t.timing(a, b));
}

const BisectingUnit::ShapeCycles& BisectingUnit::shape_cycles_miss(const Shape& k,
                                                                   std::uint64_t key,
                                                                   CycleMemo& m) {
  const int coords = k.polynomial ? 3 : 4;
  ShapeCycles v;
  const std::int64_t oslo = schedule_cycles(false, k.order, k.new_points, k.copied, coords);
  if (k.bezier) {
    v.cycles = schedule_cycles(true, k.order, k.curves, k.copied, coords);
    // The kernel reports the points the Oslo path would compute and copy (a Bézier
    // bisection copies each curve's end point per half), so its schedule is comparable.
    v.bezier_saved = oslo - v.cycles;
    if (k.polynomial)
      v.polynomial_saved = schedule_cycles(true, k.order, k.curves, k.copied, 4) - v.cycles;
  } else {
    v.cycles = oslo;
    if (k.polynomial)
      v.polynomial_saved = schedule_cycles(false, k.order, k.new_points, k.copied, 4) - v.cycles;
  }
  m = CycleMemo{key, v};
  return m.value;
}

std::int64_t BisectingUnit::stage_division_cycles(long points) const {
  if (points <= 0) return 0;
  const datapath::DatapathParams& d = params_.datapath;
  const long lanes = std::max(1, std::min(4, d.lanes));
  const long issues = points * ((4 + lanes - 1) / lanes);
  return d.div_latency + (issues - 1) * (d.pipelined ? 1 : d.div_latency);
}

void BisectingUnit::stage_divide(BisectRequest& r, sc_core::sc_time& delay) {
  arith_.begin();
  divide_factors(*r.in, *r.low, options_, &r.work);
  arith_.add();
  // A patch without factors (all ones) needs no division (divide_factors copies it).
  r.cycles = r.in->factors.empty() ? 0 : stage_division_cycles(static_cast<long>(r.in->points.size()));
  account(r.cycles, delay);
  ++stage_divisions_;
  stage_division_cycles_ += r.cycles;
  divides_ += r.work.divides;
}

void BisectingUnit::b_transport(::tlm::tlm_generic_payload& trans, sc_core::sc_time& delay) {
  BisectRequest& r = sim::request_of<BisectRequest>(trans);
  r.work = SubdivisionWork{};
  if (r.stage_division) {
    stage_divide(r, delay);
    trans.set_response_status(::tlm::TLM_OK_RESPONSE);
    return;
  }
  // One pass for both halves: the Oslo triangles of each, or one de Casteljau triangle
  // per curve (subdivide.h); the work adds up to that pass and names the path it took.
  arith_.begin();
  bisect_halves(*r.in, r.along_u, r.low, r.high, options_, &r.work, r.known);
  arith_.add();
  // Read one by one: the compiler merged the two flags into a 2-byte load over the kernel's
  // two 1-byte stores, which cannot forward from the store buffer (perf: ~40 % of this
  // function). The signal fence only stops that merge (no instruction).
  const bool bezier = r.work.bezier_path;
  std::atomic_signal_fence(std::memory_order_seq_cst);
  const bool polynomial = r.work.polynomial_path;
  const Shape shape{bezier, polynomial, r.along_u ? r.in->order_u : r.in->order_v,
                    bezier ? (r.along_u ? r.in->count_v : r.in->count_u) : 0,
                    r.work.new_points, r.work.copied_points};
  const ShapeCycles& c = shape_cycles(shape);
  r.cycles = c.cycles;
  bezier_saved_ += c.bezier_saved;
  polynomial_saved_ += c.polynomial_saved;
  if (bezier) ++bezier_;
  if (polynomial) ++polynomial_;
  account(r.cycles, delay);
  new_points_ += r.work.new_points;
  copied_points_ += r.work.copied_points;
  multiplies_ += r.work.multiplies;
  adds_ += r.work.adds;
  divides_ += r.work.divides;
  trans.set_response_status(::tlm::TLM_OK_RESPONSE);
}

}  // namespace rbsim::tlm
