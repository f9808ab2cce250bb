// sc_spawn: one process per PE.
#define SC_INCLUDE_DYNAMIC_PROCESSES

#include "tlm/subdivision/subdivision_pool.h"

#include <algorithm>
#include <array>
#include <string>

#include "tlm/subdivision/subdivision_requests.h"

namespace rbsim::tlm {

// One PE's Units: the golden algorithm's operations as timed requests to the PE's own
// SubdivisionUnit, each after a controller state as the Controller sends them (one state
// per request; test_quad's sort after one more, controller.cpp). The PE's process waits
// each request's delay (LT: the annotated delay; AT: what the unit left).
class SubdivisionPool::PeUnits : public Units {
 public:
  PeUnits(SubdivisionPool& pool, int pe) : pool_(pool), pe_(pe) {}

 protected:
  KernelPath do_subdivide(const RationalPatch& patch, Quad& out) override {
    SubdivisionRequest r = subdivide_request(patch, out);
    r.lanes_elsewhere = pool_.shared_units_;
    send(r);
    if (r.lanes_elsewhere) pool_.lane_jobs_[static_cast<std::size_t>(pe_)]->schedule = r.schedule;
    return r.path;
  }
  void do_divide(const RationalPatch& patch, RationalPatch& out) override {
    SubdivisionRequest r = divide_request(patch, out);
    send(r);
  }
  void do_test_quad(const Quad& quad, const RayBoxTester& tester, RayBoxHit (&hits)[4]) override {
    if (pool_.shared_units_) {
      pool_.test_quad_shared(pe_, quad, tester, hits);
      return;
    }
    SortRequest sort;
    SubdivisionRequest r = test_quad_request(quad, tester, sort, pool_.state_time_);
    send(r);
    for (std::size_t i = 0; i < 4; ++i) hits[i] = sort.hits[i];
  }

 public:
  // After the controller state `d` (the stages' one per request).
  void send(SubdivisionRequest& r, sc_core::sc_time d) {
    if (pe_ == 0) {
      pool_.pe0_(r, d);
    } else {
      sim::transport(pool_.sockets_[static_cast<std::size_t>(pe_ - 1)], r, d);
    }
    if (d > sc_core::SC_ZERO_TIME) sc_core::wait(d);
  }

 private:
  void send(SubdivisionRequest& r) { send(r, pool_.state_time_); }

  SubdivisionPool& pool_;
  int pe_;
};

SubdivisionPool::PeStats::PeStats(const std::string& path) : group(path) {}
SubdivisionPool::LevelStats::LevelStats(const std::string& path, int level_pes) : group(path) {
  pes += level_pes;
}

namespace {
bool tree_of(const ArchParams& p) { return p.subdivision.structure == SubdivisionStructure::tree; }
bool shares_units(const SubdivisionUnitParams& p) {
  return p.structure == SubdivisionStructure::pool && p.unit_sharing == UnitSharing::shared;
}
int shared_count(const ArchParams& p, int units) { return shares_units(p.subdivision) ? units : 0; }
// The subdivision units the module drives: the pool's P PEs or the tree's (4^L - 1) / 3.
int drives(const ArchParams& p) {
  return tree_of(p) ? tree_subdivision_units(p.subdivision.tree_levels) : p.subdivision.pes;
}
}  // namespace

SubdivisionUnitParams pe_unit_params(const SubdivisionUnitParams& p) {
  SubdivisionUnitParams pe = p;
  if (shares_units(p)) pe.box_units = pe.ray_box_units = 1;
  return pe;
}

SubdivisionPool::SubdivisionPool(sc_core::sc_module_name name, const ArchParams& p,
                                 sc_core::sc_time clock_period)
    : sc_core::sc_module(name),
      units("pe", static_cast<std::size_t>(drives(p) - 1),
            [&](const char*, std::size_t i) {
              return new SubdivisionUnit(("pe" + std::to_string(i + 1)).c_str(), pe_unit_params(p.subdivision),
                                         clock_period);
            }),
      shared_box_units("box_unit", static_cast<std::size_t>(shared_count(p, p.subdivision.box_units)),
                       [&](const char* n, std::size_t) { return new BoxUnit(n, p.subdivision.box_unit, clock_period); }),
      shared_ray_box_units("ray_box_unit", static_cast<std::size_t>(shared_count(p, p.subdivision.ray_box_units)),
                           [&](const char* n, std::size_t) {
                             return new RayBoxUnit(n, p.subdivision.ray_box_unit, clock_period);
                           }),
      sockets_("to_pe", static_cast<std::size_t>(drives(p) - 1)),
      to_shared_box_("to_box", shared_box_units.size()),
      to_shared_ray_box_("to_ray_box", shared_ray_box_units.size()),
      pes_(drives(p)),
      order_(p.subdivision.pool_order),
      onchip_entries_(static_cast<std::size_t>(p.subdivision.pool_queue_entries)),
      memory_(p.offchip_memory),
      clock_period_(clock_period),
      state_time_(clock_period * static_cast<double>(p.controller.state_cycles)),
      busy_in_traversal_(static_cast<std::size_t>(drives(p))),
      tree_levels_(tree_of(p) ? p.subdivision.tree_levels : 0),
      stats_(this->name()) {
  for (std::size_t i = 0; i < units.size(); ++i) sockets_[i].bind(units[i].target);
  for (int pe = 0; pe < pes_; ++pe) pe_units_.push_back(std::make_unique<PeUnits>(*this, pe));
  if (is_tree()) {
    jobs_.resize(static_cast<std::size_t>(pes_));
    for (int level = 1; level <= tree_levels_; ++level)
      level_stats_.push_back(std::make_unique<LevelStats>(
          std::string(this->name()) + ".level" + std::to_string(level) + "_work", 4 * tree_level_units(level)));
    level_busy_.resize(static_cast<std::size_t>(tree_levels_));
    level_idle_.resize(static_cast<std::size_t>(tree_levels_));
    for (int unit = 0; unit < pes_; ++unit) {
      group_start_.push_back(std::make_unique<sc_core::sc_event>());
      sc_core::sc_spawn([this, unit] { group_process(unit); }, sc_core::sc_gen_unique_name("tree_unit"));
    }
    return;
  }
  for (int pe = 0; pe < pes_; ++pe) {
    pe_stats_.push_back(
        std::make_unique<PeStats>(std::string(this->name()) + ".pe" + std::to_string(pe) + "_work"));
    sc_core::sc_spawn([this, pe] { pe_process(pe); }, sc_core::sc_gen_unique_name("pe_process"));
  }
  shared_units_ = shares_units(p.subdivision);
  if (!shared_units_) return;
  for (std::size_t i = 0; i < shared_box_units.size(); ++i) to_shared_box_[i].bind(shared_box_units[i].target);
  for (std::size_t i = 0; i < shared_ray_box_units.size(); ++i)
    to_shared_ray_box_[i].bind(shared_ray_box_units[i].target);
  const std::string path = this->name();
  box_arbiter_ = std::make_unique<UnitArbiter>(path + ".box_arbiter", p.subdivision.box_units, pes_, 4,
                                               clock_period, p.subdivision.arbiter_latency);
  ray_box_arbiter_ = std::make_unique<UnitArbiter>(path + ".ray_box_arbiter", p.subdivision.ray_box_units,
                                                   pes_, 4, clock_period, p.subdivision.arbiter_latency);
  for (UnitArbiter* a : {box_arbiter_.get(), ray_box_arbiter_.get()})
    sc_core::sc_spawn([a] { a->serve_process(); }, sc_core::sc_gen_unique_name("arbiter"));
  for (int pe = 0; pe < pes_; ++pe) {
    lane_jobs_.push_back(std::make_unique<LaneJob>());
    for (int lane = 0; lane < 4; ++lane)
      sc_core::sc_spawn([this, pe, lane] { lane_process(pe, lane); }, sc_core::sc_gen_unique_name("lane"));
  }
}

SubdivisionPool::~SubdivisionPool() = default;

void SubdivisionPool::configure(const SubdivisionOptions& options) {
  for (SubdivisionUnit& u : units) u.configure(options);
  for (BoxUnit& u : shared_box_units) u.configure(options.arith, options.skip_polynomial);
}
void SubdivisionPool::set_timing(TimingMode mode) {
  for (SubdivisionUnit& u : units) u.set_timing(mode);
  // The lanes time the shared units in either mode (as a SubdivisionUnit its own).
  for (BoxUnit& u : shared_box_units) u.set_timing(TimingMode::at);
  for (RayBoxUnit& u : shared_ray_box_units) u.set_timing(TimingMode::at);
}
void SubdivisionPool::set_event_free(bool on) {
  for (SubdivisionUnit& u : units) u.set_event_free(on);
}

void SubdivisionPool::traverse(PoolSearch& search, const RationalPatch& root, double root_t_near,
                               const SubdivisionOptions& options, std::size_t entry_bytes) {
  ++traversals_;
  for (auto& u : pe_units_) u->options = options;
  search_ = &search;
  entry_bytes_ = entry_bytes;
  queue_.clear();
  queue_.push_back(Node{root, 0, root_t_near, false});
  started_ = sc_core::sc_time_stamp();
  if (is_tree()) {
    traverse_tree(search);
    return;
  }
  std::fill(busy_in_traversal_.begin(), busy_in_traversal_.end(), sc_core::SC_ZERO_TIME);
  work_.notify();
  sc_core::wait(done_);
  const sc_core::sc_time elapsed = sc_core::sc_time_stamp() - started_;
  elapsed_ += static_cast<std::int64_t>(elapsed / clock_period_ + 0.5);
  // Idle for want of work: the traversal's time less the PE's busy and bus time.
  for (std::size_t pe = 0; pe < pe_stats_.size(); ++pe)
    pe_stats_[pe]->no_work +=
        static_cast<std::int64_t>((elapsed - busy_in_traversal_[pe]) / clock_period_ + 0.5);
}

SubdivisionPool::Node SubdivisionPool::take() {
  // nearest: the least t_near; depth_first: the deepest, then the least t_near. Ties keep
  // the earliest queued (the staged order: quadrants in sorted order).
  std::size_t best = 0;
  for (std::size_t i = 1; i < queue_.size(); ++i) {
    const Node& a = queue_[i];
    const Node& b = queue_[best];
    const bool better = order_ == PoolOrder::depth_first
                            ? (a.depth > b.depth || (a.depth == b.depth && a.t_near < b.t_near))
                            : a.t_near < b.t_near;
    if (better) best = i;
  }
  Node n = std::move(queue_[best]);
  queue_.erase(queue_.begin() + static_cast<std::ptrdiff_t>(best));
  return n;
}

sc_core::sc_time SubdivisionPool::bus_transfer() {
  const sc_core::sc_time now = sc_core::sc_time_stamp();
  const std::int64_t beats =
      (static_cast<std::int64_t>(entry_bytes_) + memory_.bytes_per_cycle - 1) / memory_.bytes_per_cycle;
  const sc_core::sc_time start = std::max(now, bus_free_);
  bus_free_ = start + clock_period_ * static_cast<double>(memory_.latency_cycles + beats);
  offchip_bytes_ += static_cast<std::int64_t>(entry_bytes_);
  const sc_core::sc_time wait_for = bus_free_ - now;
  sc_core::wait(wait_for);
  return wait_for;
}

void SubdivisionPool::push(Node n, sc_core::sc_time& bus) {
  queue_.push_back(std::move(n));
  work_.notify();
  if (queue_.size() > onchip_entries_) {
    ++spills_;
    bus += bus_transfer();
  }
}

void SubdivisionPool::abandon(std::int64_t entries) {
  abandoned_ += entries;
  search_->abandon(entries);
}

void SubdivisionPool::finish_if_idle() {
  if (search_ == nullptr || busy_pes_ > 0) return;
  if (!queue_.empty() && !search_->done()) return;
  if (!queue_.empty()) {  // an early exit abandons the queue, as the stages their stacks
    abandon(static_cast<std::int64_t>(queue_.size()));
    queue_.clear();
  }
  search_ = nullptr;
  done_.notify();
}

void SubdivisionPool::subdivide_node(PeUnits& units_of_pe, PoolSearch& search, const Node& n,
                                     Quad& quad, RationalPatch& divided, RayBoxHit (&hits)[4]) {
  const RationalPatch* patch = &n.patch;
  RayCounters& counters = search.counters();
  if (search.divides_at(*patch, n.depth)) {
    units_of_pe.divide(*patch, divided, counters);
    patch = &divided;
  }
  search.count_node();
  units_of_pe.subdivide(*patch, quad, counters);
  units_of_pe.test_quad(quad, search.tester(), hits, counters);
}

SubdivisionPool::Node SubdivisionPool::child_of(const Node& parent, const Quad& quad,
                                                const RayBoxHit (&hits)[4], int digit) {
  std::array<int, 4> order{};
  const int hit = sort_hit_quadrants(hits, order);
  const int rank = static_cast<int>(std::find(order.begin(), order.begin() + hit, digit) - order.begin());
  return Node{quad[static_cast<std::size_t>(digit)], parent.depth + 1, hits[digit].t_near, parent.declined,
              parent.key.child(parent.depth + 1, rank)};
}

void SubdivisionPool::lane_process(int pe, int lane) {
  LaneJob& job = *lane_jobs_[static_cast<std::size_t>(pe)];
  const auto wait_until = [](sc_core::sc_time at) {
    if (at > sc_core::sc_time_stamp()) sc_core::wait(at - sc_core::sc_time_stamp());
  };
  for (;;) {
    sc_core::wait(job.start[lane]);
    const BisectionSchedule& rows = *job.schedule;
    const std::size_t half = static_cast<std::size_t>(lane / 2);
    const RationalPatch& patch = (*job.quad)[static_cast<std::size_t>(lane)];
    // The box unit is asked for when the quadrant's first row leaves its v unit.
    wait_until(rows.row_ready(half, 0, clock_period_));
    const int b = box_arbiter_->acquire(pe, lane);
    BoxUnit& box = shared_box_units[static_cast<std::size_t>(b)];
    BoxRequest boxed{&patch};  // the arithmetic now, the time below
    sc_core::sc_time unused;
    sim::transport(to_shared_box_[static_cast<std::size_t>(b)], boxed, unused);
    const sc_core::sc_time start = sc_core::sc_time_stamp();
    const sc_core::sc_time end = boxed_by(box, patch, rows, half, start);
    box.trace_busy(start, end);
    wait_until(end);
    box_arbiter_->release(b);
    const int m = ray_box_arbiter_->acquire(pe, lane);
    RayBoxUnit& ray_box = shared_ray_box_units[static_cast<std::size_t>(m)];
    RayBoxRequest tested{&boxed.box, job.tester};
    sim::transport(to_shared_ray_box_[static_cast<std::size_t>(m)], tested, unused);
    const sc_core::sc_time tested_at = sc_core::sc_time_stamp();
    ray_box.trace_busy(tested_at, tested_at + clock_period_ * static_cast<double>(ray_box.cycles()));
    wait_until(tested_at + clock_period_ * static_cast<double>(ray_box.cycles()));
    ray_box_arbiter_->release(m);
    assign_hit(job.hits[lane], tested.hit);
    if (--job.pending == 0) job.done.notify();
  }
}

sc_core::sc_time SubdivisionPool::boxed_by(const BoxUnit& box, const RationalPatch& patch,
                                           const BisectionSchedule& rows, std::size_t half,
                                           sc_core::sc_time start) const {
  // The quadrant's rows stream through as they come (SubdivisionUnit::schedule_job's row
  // timing): a row when it has left its v unit and the unit has done the row before.
  const bool divides = box.divides(patch);
  sc_core::sc_time end = start;
  for (int i = 0; i < rows.rows[half]; ++i) {
    std::int64_t cycles = box.row_cycles(patch.count_v, i == 0, divides);
    if (i + 1 == rows.rows[half]) cycles += box.compare_cycles();
    end = std::max(end, rows.row_ready(half, i, clock_period_)) + clock_period_ * static_cast<double>(cycles);
  }
  return end;
}

sc_core::sc_time SubdivisionPool::unshared_lane_end(const LaneJob& job, int lane) const {
  const BisectionSchedule& rows = *job.schedule;
  const std::size_t half = static_cast<std::size_t>(lane / 2);
  const sc_core::sc_time boxed = boxed_by(shared_box_units[0], (*job.quad)[static_cast<std::size_t>(lane)], rows,
                                          half, rows.row_ready(half, 0, clock_period_));
  return boxed + clock_period_ * static_cast<double>(shared_ray_box_units[0].cycles());
}

void SubdivisionPool::test_quad_shared(int pe, const Quad& quad, const RayBoxTester& tester,
                                       RayBoxHit (&hits)[4]) {
  LaneJob& job = *lane_jobs_[static_cast<std::size_t>(pe)];
  const sc_core::sc_time called = sc_core::sc_time_stamp();
  job.quad = &quad;
  job.tester = &tester;
  job.pending = 4;
  for (sc_core::sc_event& e : job.start) e.notify();
  sc_core::wait(job.done);
  sc_core::sc_time unshared = called;
  for (int lane = 0; lane < 4; ++lane) unshared = std::max(unshared, unshared_lane_end(job, lane));
  const sc_core::sc_time now = sc_core::sc_time_stamp();
  if (now > unshared) job.unit_wait += now - unshared;
  // The sort after the request's state and the sort state (the stages' test_quad), and
  // after the last lane.
  SortRequest sort;
  for (std::size_t i = 0; i < 4; ++i) assign_hit(sort.hits[i], job.hits[i]);
  SubdivisionRequest r;
  r.kind = SubdivisionRequest::Kind::sort;
  r.sort = &sort;
  const sc_core::sc_time sort_at = called + 2.0 * state_time_;
  pe_units_[static_cast<std::size_t>(pe)]->send(r, sort_at > now ? sort_at - now : sc_core::SC_ZERO_TIME);
  for (std::size_t i = 0; i < 4; ++i) hits[i] = sort.hits[i];
}

void SubdivisionPool::pe_process(int pe) {
  PeUnits& units_of_pe = *pe_units_[static_cast<std::size_t>(pe)];
  PeStats& st = *pe_stats_[static_cast<std::size_t>(pe)];
  sc_core::sc_time& busy_now = busy_in_traversal_[static_cast<std::size_t>(pe)];
  const auto count_bus = [&](sc_core::sc_time wait_for) {
    st.bus_wait += static_cast<std::int64_t>(wait_for / clock_period_ + 0.5);
    busy_now += wait_for;
  };
  Quad quad;
  RationalPatch divided;
  for (;;) {
    while (search_ == nullptr || queue_.empty() || search_->done()) sc_core::wait(work_);
    PoolSearch& search = *search_;
    depth_.sample(static_cast<std::int64_t>(queue_.size()));
    const bool offchip = queue_.size() > onchip_entries_;  // one entry comes back on chip
    Node n = take();
    ++busy_pes_;
    if (offchip) {
      ++fills_;
      count_bus(bus_transfer());
    }
    if (search.pruned(n.t_near, n.key, n.depth)) {
      ++dropped_;
    } else if (!search.decided(n.patch, n.depth, n.t_near, n.declined, n.key)) {
      ++st.taken;
      const sc_core::sc_time work_start = sc_core::sc_time_stamp();
      RayBoxHit hits[4];
      sc_core::sc_time unit_wait;
      if (shared_units_) lane_jobs_[static_cast<std::size_t>(pe)]->unit_wait = sc_core::SC_ZERO_TIME;
      subdivide_node(units_of_pe, search, n, quad, divided, hits);
      if (shared_units_) unit_wait = lane_jobs_[static_cast<std::size_t>(pe)]->unit_wait;
      const sc_core::sc_time work = sc_core::sc_time_stamp() - work_start;
      // Busy, less its wait for shared units (the rest of the traversal is no work or bus).
      const std::int64_t work_cycles = static_cast<std::int64_t>(work / clock_period_ + 0.5);
      const std::int64_t wait_cycles = static_cast<std::int64_t>(unit_wait / clock_period_ + 0.5);
      st.busy += work_cycles - wait_cycles;
      st.unit_wait += wait_cycles;
      busy_now += work;
      // Only the quadrants the ray entered are queued (§6: unhit subpatches cost nothing).
      for (int digit = 0; digit < 4; ++digit) {
        if (!hits[digit].hit) continue;
        sc_core::sc_time bus;
        push(child_of(n, quad, hits, digit), bus);
        count_bus(bus);
      }
    }
    --busy_pes_;
    finish_if_idle();
  }
}

// tree: one subdivision unit of the tree, started by run_level on its job's node.
void SubdivisionPool::group_process(int unit) {
  GroupJob& job = jobs_[static_cast<std::size_t>(unit)];
  for (;;) {
    sc_core::wait(*group_start_[static_cast<std::size_t>(unit)]);
    const sc_core::sc_time start = sc_core::sc_time_stamp();
    subdivide_node(*pe_units_[static_cast<std::size_t>(unit)], *search_, job.node, job.quad, job.divided,
                   job.hits);
    job.work = sc_core::sc_time_stamp() - start;
    if (--level_pending_ == 0) level_done_.notify(sc_core::SC_ZERO_TIME);
  }
}

void SubdivisionPool::run_level(int level, const std::vector<std::pair<int, Node>>& slots) {
  const int first_unit = tree_subdivision_units(level - 1);  // level l's units follow level l-1's
  const sc_core::sc_time start = sc_core::sc_time_stamp();
  level_pending_ = static_cast<int>(slots.size());
  for (const auto& [slot, node] : slots) {
    jobs_[static_cast<std::size_t>(first_unit + slot)].node = node;
    group_start_[static_cast<std::size_t>(first_unit + slot)]->notify(sc_core::SC_ZERO_TIME);
  }
  sc_core::wait(level_done_);
  const sc_core::sc_time ran = sc_core::sc_time_stamp() - start;
  // Each of a unit's four PEs (one per quadrant) works the unit's time; the level's other
  // units, and a unit done before the slowest, idle while it runs.
  sc_core::sc_time busy;
  for (const auto& slot : slots) busy += jobs_[static_cast<std::size_t>(first_unit + slot.first)].work;
  const auto l = static_cast<std::size_t>(level - 1);
  level_busy_[l] += 4.0 * busy;
  level_idle_[l] += 4.0 * (ran * static_cast<double>(tree_level_units(level)) - busy);
  level_stats_[l]->nodes += static_cast<std::int64_t>(slots.size());
}

void SubdivisionPool::traverse_tree(PoolSearch& search) {
  std::fill(level_busy_.begin(), level_busy_.end(), sc_core::SC_ZERO_TIME);
  std::fill(level_idle_.begin(), level_idle_.end(), sc_core::SC_ZERO_TIME);
  sc_core::sc_time bus;
  std::vector<std::pair<int, Node>> slots, next;
  struct Child {
    int slot;
    int digit;
    double t_near;
  };
  std::vector<Child> children;
  while (!queue_.empty() && !search.done()) {
    depth_.sample(static_cast<std::int64_t>(queue_.size()));
    const bool offchip = queue_.size() > onchip_entries_;
    Node n = take();
    if (offchip) {
      ++fills_;
      bus += bus_transfer();
    }
    if (search.pruned(n.t_near, n.key, n.depth)) {
      ++dropped_;
      continue;
    }
    if (search.decided(n.patch, n.depth, n.t_near, n.declined, n.key)) continue;
    // Feed the tree with n: level 1's unit 0 subdivides it, each further level the
    // quadrants the search still needs, in parallel.
    slots.clear();
    slots.emplace_back(0, std::move(n));
    for (int level = 1; level <= tree_levels_ && !slots.empty(); ++level) {
      run_level(level, slots);
      const int first_unit = tree_subdivision_units(level - 1);
      children.clear();
      for (std::size_t i = 0; i < slots.size(); ++i) {
        const GroupJob& job = jobs_[static_cast<std::size_t>(first_unit + slots[i].first)];
        for (int digit = 0; digit < 4; ++digit)
          if (job.hits[digit].hit) children.push_back(Child{static_cast<int>(i), digit, job.hits[digit].t_near});
      }
      // The level's decisions, nearest quadrant first (ties in unit and digit order).
      std::stable_sort(children.begin(), children.end(),
                       [](const Child& a, const Child& b) { return a.t_near < b.t_near; });
      next.clear();
      for (std::size_t c = 0; c < children.size(); ++c) {
        if (search.done()) {  // an early exit abandons what the level found
          abandon(static_cast<std::int64_t>(children.size() - c));
          break;
        }
        const Child& ch = children[c];
        const auto& [slot, parent] = slots[static_cast<std::size_t>(ch.slot)];
        const GroupJob& job = jobs_[static_cast<std::size_t>(first_unit + slot)];
        Node child = child_of(parent, job.quad, job.hits, ch.digit);
        if (level == tree_levels_) {  // below the last level: back to the queue
          push(std::move(child), bus);
        } else if (search.pruned(child.t_near, child.key, child.depth)) {
          ++dropped_;
        } else if (!search.decided(child.patch, child.depth, child.t_near, child.declined, child.key)) {
          next.emplace_back(4 * slot + ch.digit, std::move(child));
        }
      }
      if (search.done()) {  // nor do the levels below run
        abandon(static_cast<std::int64_t>(next.size()));
        break;
      }
      slots.swap(next);
    }
  }
  if (!queue_.empty()) {  // an early exit abandons the queue, as the stages their stacks
    abandon(static_cast<std::int64_t>(queue_.size()));
    queue_.clear();
  }
  search_ = nullptr;
  const sc_core::sc_time elapsed = sc_core::sc_time_stamp() - started_;
  const auto cycles = [&](sc_core::sc_time t) { return static_cast<std::int64_t>(t / clock_period_ + 0.5); };
  elapsed_ += cycles(elapsed);
  for (int level = 1; level <= tree_levels_; ++level) {
    const auto l = static_cast<std::size_t>(level - 1);
    LevelStats& st = *level_stats_[l];
    const double pes = 4.0 * tree_level_units(level);
    const sc_core::sc_time bus_pe = pes * bus;
    st.active += cycles(elapsed);
    st.pe_busy += cycles(level_busy_[l]);
    st.idle_level += cycles(level_idle_[l]);
    st.bus_wait += cycles(bus_pe);
    st.no_work += cycles(pes * elapsed - level_busy_[l] - level_idle_[l] - bus_pe);
    // busy_cycles: the mean per PE of the summed PE-cycles so far.
    st.busy += st.pe_busy.value() / static_cast<std::int64_t>(pes) - st.busy.value();
  }
}

}  // namespace rbsim::tlm
