#include "tlm/controller.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

#include "golden/pool_search.h"
#include "tlm/subdivision/subdivision_pool.h"
#include "tlm/subdivision/subdivision_requests.h"

namespace rbsim::tlm {

// The golden algorithm's Units with every call a timed transaction. The golden
// algorithm keeps its own stacks (intersect.cpp); the entry hooks copy every entry into the
// stack modules, which store them on chip or off chip, and every entry that comes back
// (a path pop, the control-point top a resubdivision starts from) is checked bit for bit
// against the golden one: the swap model's storage is exercised, not only its timing.
class Controller::TimedUnits : public Units {
 public:
  explicit TimedUnits(Controller& c) : c_(c) {}

  // The host sends one (ray, root patch) pair: the next box test is the root's.
  void start_patch(const RationalPatch& root, const Ray& ray) {
    begin_root(root, ray);
    root_pending_ = true;
  }

 protected:
  // The operations as timed transactions; Units counts them (intersect.cpp), as it counts
  // the golden kernels'.
  KernelPath do_subdivide(const RationalPatch& patch, Quad& out) override {
    SubdivisionRequest r = subdivide_request(patch, out);
    send(r);
    cp_read_pending_ = false;
    return r.path;
  }

  KernelPath do_restore(const RationalPatch& patch, int digit, RationalPatch& out) override {
    if (cp_read_pending_) {
      // The first resubdivision after a path pop starts from the control-point stack's top.
      cp_read_pending_ = false;
      sc_core::sc_time d = c_.qk_.get_local_time();
      // Read in place, before advance() can let another process run.
      // A dropped top (spill recompute, preorder) is rebuilt from the root patch first.
      const std::uint8_t* entry =
          c_.cp_stack->top_dropped() ? rebuild_cp_top(d) : c_.cp_stack->top_entry(d);
      const bool with_factors = c_.cp_stack->with_factors();
      // The entry holds the format's values: the golden patch rounded into the format
      // (the identity for kernel outputs; the root patch pushed at depth 0 is rounded).
      // (fp64 rounds nothing: compare the patch itself, without a copy.)
      const bool exact = options.arith.format == NumberFormat::fp64 &&
                         (with_factors || patch.factors.empty());
      if (!cp_entry_holds(entry, with_factors, options.arith,
                          exact ? patch : cp_entry_value(patch, with_factors, options.arith)))
        throw std::logic_error("controller: control-point stack top differs from the golden entry");
      advance(d);
    }
    SubdivisionRequest r;
    r.kind = SubdivisionRequest::Kind::restore;
    r.patch = &patch;
    r.digit = digit;
    r.out = &out;
    send(r);
    return r.path;
  }

  // FactorRemedy::stage_division (Fig. 4 push_cp): timed on bisect_u's divider.
  void do_divide(const RationalPatch& patch, RationalPatch& out) override {
    SubdivisionRequest r = divide_request(patch, out);
    send(r);
    divided_ = true;  // the next control-point entry is this division's output
  }

  // The root patch's box test (the host's pair starts with it), on lane 0.
  RayBoxHit do_box_test(const RationalPatch& patch, const RayBoxTester& tester) override {
    if (!root_pending_)
      throw std::logic_error("controller: a box test outside the root and the quadrants");
    root_pending_ = false;
    SubdivisionRequest r;
    r.kind = SubdivisionRequest::Kind::box_test;
    r.patch = &patch;
    r.tester = &tester;
    r.lane = 0;
    send(r);
    return r.hit;
  }

  // The four lanes from one state, then the sort state: one request (SubdivisionUnit
  // test_quad). Each lane and the sort count a state transition, as four box_test and a
  // sort request would.
  void do_test_quad(const Quad& quad, const RayBoxTester& tester, RayBoxHit (&hits)[4]) override {
    SubdivisionRequest r = test_quad_request(quad, tester, sort_, state_time_);
    c_.state_transitions_ += 4;  // send() counts the fifth (and waits the lanes' state)
    send(r);
    for (std::size_t i = 0; i < 4; ++i) hits[i] = sort_.hits[i];
    // The golden algorithm sorts by the same rule and pushes the hits farthest first;
    // on_path_push_entry checks the Sorter's order against those pushes.
    pending_pushes_ = sort_.count;
  }

 public:

  void on_cp_push_entry(const RationalPatch& patch, int depth) override {
    const bool with_factors = c_.cp_stack->with_factors();
    const std::size_t bytes = c_.cp_stack->entry_bytes();
    check_cp_entry(patch, depth, with_factors, options.arith, bytes);
    note_cp_path(patch, depth);
    // Encoded straight into the new top entry (no copy of ~700 bytes per push).
    stack_op([&](sc_core::sc_time& d) {
      encode_cp_entry(patch, depth, with_factors, options.arith, bytes, c_.cp_stack->push_slot(d));
    });
  }
  void on_cp_pop() override {
    if (rebuilds_) cp_paths_.pop_back();
    stack_op([&](sc_core::sc_time& d) { c_.cp_stack->pop(d); });
  }
  void on_path_push_entry(const PathEntry& entry) override {
    if (pending_pushes_ > 0) {
      const int expected = sort_.order[static_cast<std::size_t>(--pending_pushes_)];
      if (static_cast<int>(entry.digits & 3u) != expected)
        throw std::logic_error("controller: the Sorter's order differs from the golden one");
    }
    // Encoded straight into the new top entry (encode_path_entry checks nothing, so the
    // slot is never left half written).
    stack_op([&](sc_core::sc_time& d) {
      encode_path_entry(entry, c_.path_stack->path_length(), options.arith,
                        c_.path_stack->push_slot(d));
    });
  }
  void on_path_pop_entry(const PathEntry& golden) override {
    cp_read_pending_ = true;
    last_popped_ = golden;  // the node a following control-point push holds
    PathEntry back;
    stack_op([&](sc_core::sc_time& d) {
      back = decode_path_entry(c_.path_stack->top_entry(d), c_.path_stack->path_length(),
                               options.arith);  // read in place, before the pop
      c_.path_stack->pop(d);
    });
    // fp64 stores t_near as it is; the other formats round it down (path_entry_value).
    if (!(back == (options.arith.format == NumberFormat::fp64
                       ? golden
                       : path_entry_value(golden, options.arith))))
      throw std::logic_error("controller: path stack entry differs from the golden entry");
  }


 private:
  // A new root patch: the host loads the registers, the stacks start empty.
  void begin_root(const RationalPatch& root, const Ray& ray) {
    ++c_.patches_;
    sc_core::sc_time d = c_.qk_.get_local_time();
    c_.host->load_patch(root, d, c_.unit_);
    // The cone goes to the chip when its adaptive depth will use it (a ray without one, or
    // with skip.adaptive_depth off, costs no CONE write).
    const bool cone = c_.intersect_.adaptive_depth && ray.has_cone();
    c_.host->load_ray(ray, d, c_.unit_, cone);
    c_.host->start(d, c_.unit_, cone);
    advance(d);
    check_registers(root, ray, cone);
    c_.cp_stack->reset();
    const bool postpone =
        options.oslo == OsloVariant::modified && options.postpone_division;
    c_.cp_stack->configure(root, !root.factors.empty() || postpone, options.arith);
    c_.path_stack->reset();
    cp_read_pending_ = false;
    rebuilds_ = c_.cp_stack->spill() != CpSpill::store;
    cp_paths_.clear();
    divided_ = false;
  }

  // spill recompute / preorder: what rebuilds a control-point entry, its path from the
  // entry below it (Fig. 4: the path_length digits of the node pushed at the stage
  // boundary, the path entry popped last) and whether push_cp divided it. Level 0 is the
  // root patch the host interface holds (as the golden algorithm pushed it).
  struct CpPath {
    std::uint64_t digits = 0;
    int ndigits = 0;
    int depth = 0;
    bool divided = false;
  };

  void note_cp_path(const RationalPatch& patch, int depth) {
    const bool divided = divided_;
    divided_ = false;
    if (!rebuilds_) return;
    CpPath& p = cp_paths_.emplace_back();
    p.depth = depth;
    p.divided = divided;
    if (cp_paths_.size() == 1) {
      root_entry_ = patch;
      return;
    }
    // The node pushed at a stage boundary is the path entry popped last, relative to the
    // entry below (its digits are the path stack's: nothing else is kept of it).
    if (last_popped_.depth != depth || depth - last_popped_.ndigits != cp_paths_[cp_paths_.size() - 2].depth)
      throw std::logic_error("controller: a control-point push without its path");
    p.digits = last_popped_.digits;
    p.ndigits = last_popped_.ndigits;
  }

  // The dropped top entry rebuilt (the chip holds none of the stack's entries then): from
  // the root patch, each level's path replayed as restores (two bisections each) on the
  // bisecting units, with its stage division, the AT&T preorder idea. The top-most
  // rebuild_room() levels go back on chip as a fill's block would; returns the top's bytes.
  // The caller waits for the replay: its cycles are the stack's stall cycles.
  const std::uint8_t* rebuild_cp_top(sc_core::sc_time& d) {
    const sc_core::sc_time start = c_.qk_.get_current_time();
    const std::size_t levels = c_.cp_stack->depth();
    const std::size_t kept = c_.cp_stack->rebuild_room();
    if (levels != cp_paths_.size())
      throw std::logic_error("controller: control-point paths and stack differ");
    const bool with_factors = c_.cp_stack->with_factors();
    const std::size_t bytes = c_.cp_stack->entry_bytes();
    const RationalPatch* source = &root_entry_;
    int next = 0;  // ping-pong: the output buffer of the next operation
    std::int64_t restores = 0, divisions = 0;
    std::uint8_t* top = nullptr;
    for (std::size_t level = 0; level < levels; ++level) {
      const CpPath& p = cp_paths_[level];
      if (level > 0) {
        for (int k = p.ndigits - 1; k >= 0; --k) {
          SubdivisionRequest r;
          r.kind = SubdivisionRequest::Kind::restore;
          r.patch = source;
          r.digit = static_cast<int>((p.digits >> (2 * k)) & 3u);
          r.out = &rebuilt_[next];
          send(r);
          source = &rebuilt_[next];
          next ^= 1;
          ++restores;
        }
        if (p.divided) {
          SubdivisionRequest r = divide_request(*source, rebuilt_[next]);
          send(r);
          source = &rebuilt_[next];
          next ^= 1;
          ++divisions;
        }
      }
      if (level + kept >= levels) {
        top = c_.cp_stack->rebuilt_slot();
        encode_cp_entry(*source, p.depth, with_factors, options.arith, bytes, top);
      }
    }
    if (top == nullptr) {  // preorder: the top lives in the unit's registers only
      rebuilt_entry_.resize(bytes);
      top = rebuilt_entry_.data();
      encode_cp_entry(*source, cp_paths_.back().depth, with_factors, options.arith, bytes, top);
    }
    c_.cp_stack->count_rebuild(
        restores, divisions,
        static_cast<std::int64_t>((c_.qk_.get_current_time() - start) / c_.clock_period_ + 0.5));
    d = c_.qk_.get_local_time();
    return top;
  }

  static bool same(const void* a, const void* b, std::size_t n) {
    return std::memcmp(a, b, n) == 0;
  }
  // The chip computes on the registers' contents; they must be the host's operands bit for
  // bit (the register map round-trips every number).
  // With the cone, its registers too: the traversal below reads the host's Ray, which is
  // then the chip's bit for bit (without, the traversal takes no adaptive-depth stop).
  void check_registers(const RationalPatch& root, const Ray& ray, bool cone) const {
    const Ray r = c_.registers->ray(c_.unit_);
    const bool ok =
        c_.registers->holds_patch(root, c_.unit_) && same(&r.origin, &ray.origin, sizeof r.origin) &&
        same(&r.direction, &ray.direction, sizeof r.direction) && r.t_min == ray.t_min &&
        (r.t_max == ray.t_max) &&
        (!cone || (same(&r.cone_width, &ray.cone_width, sizeof r.cone_width) &&
                   same(&r.cone_spread, &ray.cone_spread, sizeof r.cone_spread)));
    if (!ok) throw std::logic_error("controller: host registers differ from the host's operands");
    c_.registers->clear_start(c_.unit_);
  }

 public:
  // End of a ray: the chip posts the result registers, the host reads them back.
  void finish_ray(const SceneHit& h, const RayCounters& counters, std::uint64_t cycles) {
    c_.registers->set_result(
        h.hit, h.t, h.u, h.v,
        {static_cast<std::uint64_t>(counters.nodes), static_cast<std::uint64_t>(counters.leaves),
         static_cast<std::uint64_t>(counters.box_tests),
         static_cast<std::uint64_t>(counters.bisections), cycles},
        c_.unit_);
    sc_core::sc_time d = c_.qk_.get_local_time();
    const HostResult r = c_.host->read_result(d, c_.unit_);
    advance(d);
    if (r.hit != h.hit || std::memcmp(&r.t, &h.t, sizeof r.t) != 0)
      throw std::logic_error("controller: result registers differ from the result");
  }

 private:
  template <typename Fn>
  void stack_op(Fn&& fn) {
    sc_core::sc_time d = c_.qk_.get_local_time();
    fn(d);
    advance(d);
  }

  void send(SubdivisionRequest& r) {
    sc_core::sc_time d = c_.qk_.get_local_time();
    ++c_.state_transitions_;
    d += state_time_;
    sim::transport(c_.subdivision, r, d);
    advance(d);
  }

  void advance(const sc_core::sc_time& d) {
    c_.qk_.set(d);
    if (c_.mode_ == TimingMode::at || c_.qk_.need_sync()) c_.qk_.sync();
  }

  Controller& c_;
  // One state of the Controller's state machine.
  const sc_core::sc_time state_time_ =
      c_.clock_period_ * static_cast<double>(c_.params_.state_cycles);
  bool root_pending_ = false;
  SortRequest sort_;
  bool cp_read_pending_ = false;
  int pending_pushes_ = 0;  // hits of the last sort not yet pushed
  // spill recompute / preorder (rebuild_cp_top).
  bool rebuilds_ = false;
  bool divided_ = false;  // the last operation was a stage division
  PathEntry last_popped_;
  std::vector<CpPath> cp_paths_;  // one per control-point entry, bottom first
  RationalPatch root_entry_;
  RationalPatch rebuilt_[2];
  std::vector<std::uint8_t> rebuilt_entry_;
};

Controller::Controller(sc_core::sc_module_name name, const ControllerParams& params,
                       sc_core::sc_time clock_period)
    : sc_core::sc_module(name),
      subdivision("subdivision"),
      cp_stack("cp_stack"),
      path_stack("path_stack"),
      host("host"),
      registers("registers"),
      params_(params),
      clock_period_(clock_period),
      stats_(this->name()) {
  SC_THREAD(run);
}

void Controller::set_job(const Scene& scene, const std::vector<Ray>& rays,
                         const IntersectParams& params) {
  scene_ = &scene;
  rays_ = &rays;
  intersect_ = params;
}

void Controller::run() {
  for (;;) {
    if (scene_ && rays_) run_batch();
    if (!batches_) return;
    wait(batch_event_);
  }
}

void Controller::set_unit(int index, int count) {
  if (count < 1 || index < 0 || index >= count)
    throw std::invalid_argument("controller: unit " + std::to_string(index) + " of " +
                                std::to_string(count));
  unit_ = index;
  units_ = count;
}

void Controller::run_batch() {
  TimedUnits dp(*this);
  // The stacks' entries follow this job's parameters (they are empty between jobs).
  path_stack->configure(intersect_.path_length, intersect_.max_depth, intersect_.subdivision.arith);
  dp.options = intersect_.subdivision;
  // Each unit's golden traversal state apart: the Controllers are coroutines on one thread.
  dp.workspace = unit_;
  qk_.reset();
  results_.clear();
  ray_indices_.clear();
  results_.reserve(rays_->size() / static_cast<std::size_t>(units_) + 1);
  // static: rays unit, unit + N, ...; dynamic: the shared queue's next ray, taken at this
  // unit's own time (synchronised first, so an idle unit never waits on a busy one's quantum).
  const bool dynamic = dispatch_ == Dispatch::first_idle;
  const auto next_ray = [&](std::size_t previous) -> std::size_t {
    if (!dynamic) return previous == ChipRegistersIf::kNoRay ? static_cast<std::size_t>(unit_)
                                                          : previous + static_cast<std::size_t>(units_);
    qk_.sync();
    return registers->take_ray(unit_);
  };
  for (std::size_t index = next_ray(ChipRegistersIf::kNoRay);
       index != ChipRegistersIf::kNoRay && index < rays_->size(); index = next_ray(index)) {
    const Ray& ray = (*rays_)[index];
    ray_indices_.push_back(index);
    tracing_ = rays_before_ + index < static_cast<std::size_t>(traced_rays_);
    const sc_core::sc_time start = qk_.get_current_time();
    const StackTraffic cp_before = cp_stack->traffic(), path_before = path_stack->traffic();
    TraceResult& r = results_.emplace_back();  // filled in place (no copy per ray)
    // The golden scene query with the chip behind its per-(ray, patch) callback: the same
    // candidates in the same order as intersect_scene(..., Units*), which wraps
    // intersect_patch exactly so.
    QueryCounters& query = r.query;
    const SceneHit h = intersect_scene(
        *scene_, ray, intersect_, r.counters,
        [&](int patch, const Ray& pair_ray, RayCounters& counters) {
          const RationalPatch& root = scene_->patches[static_cast<std::size_t>(patch)];
          dp.start_patch(root, pair_ray);
          if (pool_ == nullptr) return intersect_patch(root, pair_ray, intersect_, counters, &dp);
          // The pool's PEs traverse from this unit's time; the Controller waits for them.
          return intersect_patch_pool(
              root, pair_ray, intersect_, counters, dp,
              [&](PoolSearch& search, const RationalPatch& searched, double t_near) {
                qk_.sync();
                pool_->traverse(search, searched, t_near, intersect_.subdivision,
                                cp_stack->entry_bytes());
              });
        },
        query_, &query);
    host_candidates_ += query.candidates;
    static_cast<SceneHit&>(r) = h;
    r.cycles = static_cast<std::uint64_t>((qk_.get_current_time() - start) / clock_period_ + 0.5);
    dp.finish_ray(h, r.counters, r.cycles);
    r.cp = cp_stack->traffic() - cp_before;
    r.path = path_stack->traffic() - path_before;
    ++rays_done_;
    ray_cycles_ += static_cast<std::int64_t>(r.cycles);
    cycles_per_ray_.sample(static_cast<std::int64_t>(r.cycles));
  }
  tracing_ = false;
  rays_before_ += rays_->size();
  qk_.sync();
}

}  // namespace rbsim::tlm
