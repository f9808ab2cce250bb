// List schedulers of the bisecting unit's operation DAG: the paper's step accounting
// (Table 1's S, Table 2's time estimate) and a cycle-accurate one.
#include "datapath/schedule.h"

#include <algorithm>
#include <iterator>
#include <stdexcept>
#include <tuple>

namespace rbsim::datapath {
namespace {

std::size_t at(int i) { return static_cast<std::size_t>(i); }

int latency_of(OpKind k, const DatapathParams& p, bool adders_free) {
  switch (k) {
    case OpKind::mul: return p.mul_latency;
    case OpKind::sub:
    case OpKind::add: return adders_free ? 0 : p.add_latency;
    case OpKind::div: return p.div_latency;
    case OpKind::cmp: return p.cmp_latency;
    case OpKind::load: return p.move_cycles;
  }
  return 1;
}

// On equal latency (free adders weigh zero) the chain with more ops is the one the
// paper counts: T1 -> U1 -> sum, not T1 -> U1.
bool longer(const ChainCost& a, const ChainCost& b) {
  const int na = a.mul + a.add + a.div + a.cmp + a.moves;
  const int nb = b.mul + b.add + b.div + b.cmp + b.moves;
  return a.cycles != b.cycles ? a.cycles > b.cycles : na > nb;
}

void finish_utilization(Schedule& s) {
  long units = 0, busy = 0;
  std::vector<long> units_k(kFuKinds, 0), busy_k(kFuKinds, 0);
  for (std::size_t i = 0; i < s.pools.size(); ++i) {
    const auto k = static_cast<std::size_t>(s.pools[i].kind);
    units += s.pools[i].count;
    busy += s.busy[i];
    units_k[k] += s.pools[i].count;
    busy_k[k] += s.busy[i];
  }
  const auto ratio = [&s](long b, long u) {
    return u > 0 && s.length > 0 ? static_cast<double>(b) / static_cast<double>(u * s.length)
                                 : -1.0;
  };
  s.utilization = ratio(busy, units);
  s.utilization_by_kind.assign(kFuKinds, -1.0);
  for (std::size_t k = 0; k < units_k.size(); ++k) s.utilization_by_kind[k] = ratio(busy_k[k], units_k[k]);
}

// Paper accounting. Every step, each CU performs one activation for the (R_i, f_i)
// computation it holds: each of its wired units fires at most once, an op may use the
// result of another op of the same step only from an earlier wiring stage, and a serial
// CU (Fig. 12) runs the R_i phase to completion before the f_i phase. A CU takes the
// next computation (program order of Fig. 6) once all its inputs are in the register
// field. Values cross computations through registers only, i.e. to a later step.
class PaperScheduler {
 public:
  PaperScheduler(const OpDag& dag, const DatapathParams& r)
      : dag_(dag), r_(r), wiring_(cu_wiring(r)), phased_(r.unit == UnitKind::serial) {
    s_.accounting = Accounting::paper;
    for (int cu = 0; cu < r.cus; ++cu) {
      stage_pool_.emplace_back();
      for (const CuStage& st : wiring_) {
        stage_pool_.back().push_back(static_cast<int>(s_.pools.size()));
        s_.pools.push_back({st.kind, cu, st.count, latency_of(op_kind_for(st.kind), r, false), true});
      }
    }
    for (const FuPool& pool : fu_pools(r))
      if (pool.cu < 0) s_.pools.push_back(pool);
    s_.placement.assign(dag.ops.size(), Placement{});
    s_.busy.assign(s_.pools.size(), 0);
    const std::size_t nu = dag.updates.size();
    ext_preds_.resize(nu);
    ext_anti_.resize(nu);
    remaining_.assign(nu, 0);
    started_.assign(nu, false);
    cu_updates_.resize(at(r.cus));
    first_unstarted_.assign(at(r.cus), 0);
    for (std::size_t u = 0; u < nu; ++u) {
      cu_updates_[at(dag.updates[u].cu)].push_back(static_cast<int>(u));
      remaining_[u] = static_cast<int>(dag.updates[u].ops.size());
    }
    for (std::size_t i = 0; i < dag.ops.size(); ++i) {
      const Op& op = dag.ops[i];
      if (op.update < 0) {
        unit_ops_.push_back(static_cast<int>(i));
        continue;
      }
      for (int p : op.preds)
        if (dag.ops[at(p)].update != op.update) ext_preds_[at(op.update)].push_back(p);
      for (int a : op.anti)
        if (dag.ops[at(a)].update != op.update) ext_anti_[at(op.update)].push_back(a);
    }
  }

  Schedule run() {
    const long n = static_cast<long>(dag_.ops.size());
    std::vector<int> current(at(r_.cus), -1);
    long placed = 0, step = 0, last_progress = 0;
    while (placed < n) {
      used_.assign(s_.pools.size(), 0);
      std::vector<Phase> phase(at(r_.cus), Phase::r);
      for (int cu = 0; cu < r_.cus; ++cu) {
        int& cur = current[at(cu)];
        if (cur < 0) cur = next_update(cu, step);
        if (cur >= 0 && phased_) phase[at(cu)] = lowest_phase(cur);
      }
      for (bool changed = true; changed;) {
        changed = false;
        for (int cu = 0; cu < r_.cus; ++cu) {
          const int cur = current[at(cu)];
          if (cur < 0) continue;
          for (int id : dag_.updates[at(cur)].ops) {
            if (placed_op(id) || (phased_ && dag_.ops[at(id)].phase != phase[at(cu)])) continue;
            if (try_cu_op(id, cu, step)) {
              changed = true;
              ++placed;
              --remaining_[at(cur)];
            }
          }
        }
        for (int id : unit_ops_) {
          if (!placed_op(id) && try_unit_op(id, step)) {
            changed = true;
            ++placed;
          }
        }
        if (changed) last_progress = step;
      }
      for (int& cur : current)
        if (cur >= 0 && remaining_[at(cur)] == 0) cur = -1;
      if (step - last_progress > n + 64)
        throw std::logic_error("datapath: paper schedule made no progress (dependency cycle)");
      ++step;
    }
    s_.length = 0;
    for (const Placement& pl : s_.placement) s_.length = std::max(s_.length, pl.finish + 1);
    finish_utilization(s_);
    return std::move(s_);
  }

 private:
  static OpKind op_kind_for(FuKind k) {
    switch (k) {
      case FuKind::multiplier: return OpKind::mul;
      case FuKind::adder: return OpKind::add;
      case FuKind::divider: return OpKind::div;
      case FuKind::comparator: return OpKind::cmp;
      case FuKind::port: return OpKind::load;
    }
    return OpKind::mul;
  }

  bool placed_op(int id) const { return s_.placement[at(id)].start >= 0; }
  bool placed_before(int id, long step) const {
    const long st = s_.placement[at(id)].start;
    return st >= 0 && st < step;
  }

  Phase lowest_phase(int u) const {
    Phase lo = Phase::f;
    for (int id : dag_.updates[at(u)].ops)
      if (!placed_op(id) && dag_.ops[at(id)].phase == Phase::r) lo = Phase::r;
    return lo;
  }

  // Program order among the computations bound to this CU whose inputs are ready. A
  // computation that overwrites a register still to be read by a later-started
  // computation of the same CU would deadlock it, so it waits for those reads.
  int next_update(int cu, long step) {
    const std::vector<int>& mine = cu_updates_[at(cu)];
    std::size_t& first = first_unstarted_[at(cu)];
    while (first < mine.size() && started_[at(mine[first])]) ++first;
    for (std::size_t n = first; n < mine.size(); ++n) {
      const int u = mine[n];
      if (started_[at(u)]) continue;
      bool ok = true;
      for (int p : ext_preds_[at(u)]) ok = ok && placed_before(p, step);
      for (int a : ext_anti_[at(u)]) {
        const int au = dag_.ops[at(a)].update;
        const bool other_cu = au < 0 || dag_.updates[at(au)].cu != cu;
        ok = ok && (placed_op(a) || other_cu);
      }
      if (ok) {
        started_[at(u)] = true;
        return u;
      }
    }
    return -1;
  }

  bool try_cu_op(int id, int cu, long step) {
    const Op& op = dag_.ops[at(id)];
    int min_stage = 0;
    for (int p : op.preds) {
      const Placement& pp = s_.placement[at(p)];
      if (pp.start < 0) return false;
      if (pp.start == step) {
        if (dag_.ops[at(p)].update != op.update) return false;  // no chaining across computations
        min_stage = std::max(min_stage, pp.stage + 1);
      }
    }
    for (int a : op.anti)
      if (!placed_op(a)) return false;
    const FuKind want = fu_of(op.kind);
    for (std::size_t st = at(min_stage); st < wiring_.size(); ++st) {
      const int pool = stage_pool_[at(cu)][st];
      if (wiring_[st].kind != want || used_[at(pool)] >= wiring_[st].count) continue;
      place(id, step, pool, static_cast<int>(st));
      return true;
    }
    return false;
  }

  bool try_unit_op(int id, long step) {
    const Op& op = dag_.ops[at(id)];
    for (int p : op.preds)
      if (!placed_before(p, step)) return false;
    for (int a : op.anti)
      if (!placed_op(a)) return false;
    for (std::size_t pool = 0; pool < s_.pools.size(); ++pool) {
      const FuPool& fp = s_.pools[pool];
      if (fp.cu >= 0 || fp.kind != fu_of(op.kind) || used_[pool] >= fp.count) continue;
      place(id, step, static_cast<int>(pool), 0);
      return true;
    }
    return false;
  }

  void place(int id, long step, int pool, int stage) {
    Placement& pl = s_.placement[at(id)];
    pl.start = step;
    pl.finish = step;
    pl.pool = pool;
    pl.unit = used_[at(pool)]++;
    pl.stage = stage;
    ++s_.busy[at(pool)];
  }

  const OpDag& dag_;
  const DatapathParams& r_;
  std::vector<CuStage> wiring_;
  bool phased_;
  Schedule s_;
  std::vector<std::vector<int>> stage_pool_;  // [cu][stage] -> pool
  std::vector<std::vector<int>> ext_preds_, ext_anti_;  // per update
  std::vector<int> remaining_;
  std::vector<bool> started_;
  std::vector<std::vector<int>> cu_updates_;
  std::vector<std::size_t> first_unstarted_;  // per CU, into cu_updates_
  std::vector<int> unit_ops_;
  std::vector<int> used_;  // per pool, this step
};

}  // namespace

Schedule schedule_paper(const OpDag& dag, const DatapathParams& resolved) {
  return PaperScheduler(dag, resolved).run();
}

// Cycle accounting: classic list scheduling. Each cycle, ready ops issue in order of
// their latency-weighted distance to the end of the DAG onto a free unit of their CU
// (any of its multipliers takes any product: no wiring stages, no phases). A unit
// accepts a new op every cycle when pipelined, else after the previous one completes.
Schedule schedule_cycles(const OpDag& dag, const DatapathParams& r) {
  Schedule s;
  s.accounting = Accounting::cycles;
  s.pools = fu_pools(r);
  s.busy.assign(s.pools.size(), 0);
  const std::size_t n = dag.ops.size();
  s.placement.assign(n, Placement{});

  std::vector<int> pool_of(n, -1);
  std::vector<int> lat(n, 1);
  for (std::size_t i = 0; i < n; ++i) {
    const Op& op = dag.ops[i];
    const int cu = op.update >= 0 ? dag.updates[at(op.update)].cu : -1;
    for (std::size_t p = 0; p < s.pools.size(); ++p)
      if (s.pools[p].cu == cu && s.pools[p].kind == fu_of(op.kind)) pool_of[i] = static_cast<int>(p);
    if (pool_of[i] < 0)
      throw std::logic_error("datapath: no " + to_string(fu_of(op.kind)) + " for op " + op.label);
    lat[i] = s.pools[at(pool_of[i])].latency;
  }
  // Ops are in topological order (preds and anti readers have lower indices).
  std::vector<std::vector<int>> succs(n);
  std::vector<int> waiting(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    for (int p : dag.ops[i].preds) succs[at(p)].push_back(static_cast<int>(i));
    waiting[i] = static_cast<int>(dag.ops[i].preds.size());
  }
  std::vector<long> prio(n, 0);
  for (std::size_t i = n; i-- > 0;) {
    long tail = 0;
    for (int q : succs[i]) tail = std::max(tail, prio[at(q)]);
    prio[i] = std::max(prio[i], lat[i] + tail);
    // A reader gates the writer of the register it reads (anti edge, zero latency), so
    // it inherits the writer's urgency; readers have lower indices than their writers.
    for (int a : dag.ops[i].anti) prio[at(a)] = std::max(prio[at(a)], prio[i]);
  }
  std::vector<std::vector<long>> next_free(s.pools.size());
  for (std::size_t p = 0; p < s.pools.size(); ++p) next_free[p].assign(at(s.pools[p].count), 0);

  std::vector<int> ready;
  for (std::size_t i = 0; i < n; ++i)
    if (waiting[i] == 0) ready.push_back(static_cast<int>(i));
  const auto urgent = [&prio](int a, int b) {
    return prio[at(a)] != prio[at(b)] ? prio[at(a)] > prio[at(b)] : a < b;
  };
  std::sort(ready.begin(), ready.end(), urgent);
  std::vector<int> released, merged;
  std::size_t placed = 0;
  std::vector<int> free_units(s.pools.size(), 0);
  for (long t = 0; placed < n; ++t) {
    released.clear();
    int free_total = 0;
    for (std::size_t p = 0; p < s.pools.size(); ++p) {
      free_units[p] = static_cast<int>(
          std::count_if(next_free[p].begin(), next_free[p].end(), [t](long f) { return f <= t; }));
      free_total += free_units[p];
    }
    for (bool changed = true; changed && free_total > 0;) {
      changed = false;
      for (auto it = ready.begin(); it != ready.end() && free_total > 0;) {
        const int id = *it;
        const Op& op = dag.ops[at(id)];
        if (free_units[at(pool_of[at(id)])] == 0) {
          ++it;
          continue;
        }
        bool ok = true;
        for (int p : op.preds) ok = ok && s.placement[at(p)].finish <= t;
        for (int a : op.anti) ok = ok && s.placement[at(a)].start >= 0;
        const int pool = pool_of[at(id)];
        auto& units = next_free[at(pool)];
        const auto unit = std::find_if(units.begin(), units.end(), [t](long f) { return f <= t; });
        if (!ok || unit == units.end()) {
          ++it;
          continue;
        }
        const FuPool& fp = s.pools[at(pool)];
        // A zero-cycle move still takes its unit's issue slot for the cycle.
        const long occupancy = fp.pipelined ? 1 : std::max(1, fp.latency);
        *unit = t + occupancy;
        --free_units[at(pool)];
        --free_total;
        s.busy[at(pool)] += occupancy;
        Placement& pl = s.placement[at(id)];
        pl.start = t;
        pl.finish = t + lat[at(id)];
        pl.pool = pool;
        pl.unit = static_cast<int>(unit - units.begin());
        ++placed;
        for (int q : succs[at(id)])
          if (--waiting[at(q)] == 0) released.push_back(q);
        it = ready.erase(it);
        changed = true;
      }
    }
    // Keep the ready list sorted by merging (a full sort per cycle dominated the run
    // time of long bisections).
    std::sort(released.begin(), released.end(), urgent);
    merged.clear();
    std::merge(ready.begin(), ready.end(), released.begin(), released.end(),
               std::back_inserter(merged), urgent);
    ready.swap(merged);
  }
  for (const Placement& pl : s.placement) s.length = std::max(s.length, pl.finish);
  finish_utilization(s);
  return s;
}

std::string to_string(const ChainCost& c, bool with_adders) {
  std::string out;
  const auto term = [&out](int count, const char* unit) {
    if (count == 0) return;
    if (!out.empty()) out += " + ";
    out += std::to_string(count) + unit;
  };
  term(c.div, "D");
  term(c.mul, "M");
  if (with_adders) term(c.add, "A");
  term(c.cmp, "C");
  term(c.moves, "L");
  return out.empty() ? "0" : out;
}

ChainCost chain_cost(const OpDag& dag, const Schedule& paper, const DatapathParams& p,
                     bool adders_free, const std::vector<long>& steps, int update) {
  std::vector<std::vector<int>> by_step(at(static_cast<int>(paper.length)));
  for (std::size_t i = 0; i < dag.ops.size(); ++i)
    if (update < 0 || dag.ops[i].update == update)
      by_step[at(static_cast<int>(paper.placement[i].start))].push_back(static_cast<int>(i));
  std::vector<ChainCost> arrival(dag.ops.size());
  ChainCost total;
  for (long step : steps) {
    ChainCost longest;
    for (int id : by_step[at(static_cast<int>(step))]) {
      const Op& op = dag.ops[at(id)];
      ChainCost c;
      for (int q : op.preds)
        if (paper.placement[at(q)].start == step && (update < 0 || dag.ops[at(q)].update == update) &&
            longer(arrival[at(q)], c))
          c = arrival[at(q)];
      c.cycles += latency_of(op.kind, p, adders_free);
      switch (op.kind) {
        case OpKind::mul: ++c.mul; break;
        case OpKind::sub:
        case OpKind::add: ++c.add; break;
        case OpKind::div: ++c.div; break;
        case OpKind::cmp: ++c.cmp; break;
        case OpKind::load: ++c.moves; break;
      }
      arrival[at(id)] = c;
      if (longer(c, longest)) longest = c;
    }
    total.mul += longest.mul;
    total.add += longest.add;
    total.div += longest.div;
    total.cmp += longest.cmp;
    total.moves += longest.moves;
    total.cycles += longest.cycles;
  }
  return total;
}

std::vector<long> steps_of_update(const OpDag& dag, const Schedule& paper, int update) {
  std::vector<long> steps;
  for (int id : dag.updates[at(update)].ops) steps.push_back(paper.placement[at(id)].start);
  std::sort(steps.begin(), steps.end());
  steps.erase(std::unique(steps.begin(), steps.end()), steps.end());
  return steps;
}

DatapathSchedule schedule_points(const DatapathParams& p, int order, long points) {
  DatapathSchedule d;
  d.params = resolve(p, order);
  d.order = order;
  d.points = points;
  d.units = unit_counts(d.params);
  d.dag = build_dag(d.params, order, points);
  d.paper = schedule_paper(d.dag, d.params);
  d.cycles = schedule_cycles(d.dag, d.params);
  for (std::size_t u = 0; u < d.dag.updates.size(); ++u) {
    if (d.dag.updates[u].round != 1) continue;
    const int id = static_cast<int>(u);
    d.time_per_update = chain_cost(d.dag, d.paper, d.params, true, steps_of_update(d.dag, d.paper, id), id);
    break;
  }
  std::vector<long> all(at(static_cast<int>(d.paper.length)));
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<long>(i);
  d.paper_time = chain_cost(d.dag, d.paper, d.params, false, all);
  for (const Op& op : d.dag.ops) ++d.op_counts[to_string(op.kind)];
  return d;
}

DatapathSchedule schedule_control_point(const DatapathParams& p, int order) {
  return schedule_points(p, order, 1);
}

BisectionTiming time_bisection(const DatapathParams& p, int order, long new_points,
                               long copied_points) {
  const DatapathParams r = resolve(p, order);
  if (new_points < 0 || copied_points < 0)
    throw std::invalid_argument("new_points and copied_points must be >= 0");
  BisectionTiming t;
  t.new_points = new_points;
  t.copied_points = copied_points;
  if (new_points > 0) {
    const DatapathSchedule d = schedule_points(r, order, new_points);
    t.paper_steps = d.paper.length;
    t.compute_cycles = d.cycles.length;
    t.utilization = d.cycles.utilization;
  }
  // A copied control point is moved, not computed; it shares the register-field write
  // port with the CU results, so the moves follow the computation.
  t.copy_cycles = copied_points * r.move_cycles;
  t.cycles = t.compute_cycles + t.copy_cycles;
  t.microseconds = static_cast<double>(t.cycles) / r.clock_mhz;
  return t;
}

BisectionTimer::BisectionTimer(const DatapathParams& p, int order)
    : params_(resolve(p, order)), order_(order) {}

const BisectionTiming& BisectionTimer::casteljau(long curves, long copied_points) {
  const auto key = std::make_pair(curves, copied_points);
  auto it = casteljau_cache_.find(key);
  if (it == casteljau_cache_.end())
    it = casteljau_cache_.emplace(key, time_casteljau(params_, order_, curves, copied_points)).first;
  return it->second;
}

const BisectionTiming& BisectionTimer::timing(long new_points, long copied_points) {
  const auto key = std::make_pair(new_points, copied_points);
  auto it = cache_.find(key);
  if (it == cache_.end())
    it = cache_.emplace(key, time_bisection(params_, order_, new_points, copied_points)).first;
  return it->second;
}

BisectionTimer& shared_timer(const DatapathParams& p, int order) {
  // Every field of the parameters (the schedule depends on all of them) and the order. The
  // size check catches most new fields that fields() misses (not one in a padding hole).
  const auto key = std::make_tuple(fields(p), order);
  static_assert(sizeof(DatapathParams) == 64, "a new DatapathParams field belongs in fields()");
  thread_local std::map<decltype(key), BisectionTimer> timers;
  auto it = timers.find(key);
  if (it == timers.end()) it = timers.emplace(key, BisectionTimer(p, order)).first;
  return it->second;
}

}  // namespace rbsim::datapath
