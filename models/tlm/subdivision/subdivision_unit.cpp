// sc_spawn: one process per v unit, box unit and ray-box unit (AT pipeline).
#define SC_INCLUDE_DYNAMIC_PROCESSES

#include "tlm/subdivision/subdivision_unit.h"

#include <algorithm>

namespace rbsim::tlm {

SubdivisionUnit::SubdivisionUnit(sc_core::sc_module_name name,
                                 const SubdivisionUnitParams& params,
                                 sc_core::sc_time clock_period)
    : sc_core::sc_module(name),
      target("target"),
      bisect_u("bisect_u", params.bisecting_unit, clock_period),
      bisect_v0("bisect_v0", params.bisecting_unit, clock_period),
      bisect_v1("bisect_v1", params.bisecting_unit, clock_period),
      box_units("box_unit", static_cast<std::size_t>(params.box_units),
                [&](const char* n, std::size_t) {
                  return new BoxUnit(n, params.box_unit, clock_period);
                }),
      ray_box_units("ray_box_unit", static_cast<std::size_t>(params.ray_box_units),
                    [&](const char* n, std::size_t) {
                      return new RayBoxUnit(n, params.ray_box_unit, clock_period);
                    }),
      sorter("sorter", params.sorter, clock_period),
      to_bisect_u("to_bisect_u"),
      to_bisect_v0("to_bisect_v0"),
      to_bisect_v1("to_bisect_v1"),
      to_box("to_box", box_units.size()),
      to_ray_box("to_ray_box", ray_box_units.size()),
      to_sorter("to_sorter"),
      clock_period_(clock_period),
      u_start_("u_start", 1),
      // A row FIFO holds every row of a half (at most kMaxKnots), so no producer blocks.
      to_v_("to_v", 2, [](const char* n, std::size_t) { return new sc_core::sc_fifo<int>(n, 64); }),
      to_box_rows_("to_box_rows", 4,
                   [](const char* n, std::size_t) { return new sc_core::sc_fifo<int>(n, 64); }),
      to_ray_box_("to_ray_box_fifo", 4,
                  [](const char* n, std::size_t) { return new sc_core::sc_fifo<int>(n, 1); }),
      lanes_done_("lanes_done", 4),
      restore_done_("restore_done", 1),
      stats_(this->name()) {
  target.bind(*this);
  to_bisect_u.bind(bisect_u.target);
  to_bisect_v0.bind(bisect_v0.target);
  to_bisect_v1.bind(bisect_v1.target);
  for (std::size_t i = 0; i < box_units.size(); ++i) to_box[i].bind(box_units[i].target);
  for (std::size_t i = 0; i < ray_box_units.size(); ++i) to_ray_box[i].bind(ray_box_units[i].target);
  to_sorter.bind(sorter.target);
  // The AT processes; in LT they block on empty FIFOs and cost nothing.
  SC_THREAD(u_process);
  for (int i = 0; i < 2; ++i) sc_core::sc_spawn([this, i] { v_process(i); }, sc_core::sc_gen_unique_name("v_process"));
  for (int i = 0; i < 4; ++i) {
    if (i < static_cast<int>(box_units.size()))
      sc_core::sc_spawn([this, i] { box_process(i); }, sc_core::sc_gen_unique_name("box_process"));
    if (i < static_cast<int>(ray_box_units.size()))
      sc_core::sc_spawn([this, i] { ray_box_process(i); },
                        sc_core::sc_gen_unique_name("ray_box_process"));
  }
}

void SubdivisionUnit::set_timing(TimingMode mode) {
  mode_ = mode;
  // In both modes this unit times its sub-units from the schedule and traces them itself
  // (LT: at the caller's local time), so their own accounting only counts.
  for (sim::Unit* u : std::initializer_list<sim::Unit*>{&bisect_u, &bisect_v0, &bisect_v1, &sorter})
    u->set_timing(TimingMode::at);
  for (BoxUnit& u : box_units) u.set_timing(TimingMode::at);
  for (RayBoxUnit& u : ray_box_units) u.set_timing(TimingMode::at);
}

void SubdivisionUnit::attach_trace(sim::BusyTrace* trace, int pid, const bool* gate) {
  for (sim::Unit* u : std::initializer_list<sim::Unit*>{&bisect_u, &bisect_v0, &bisect_v1})
    u->attach_trace(trace, pid, gate);
  for (BoxUnit& u : box_units) u.attach_trace(trace, pid, gate);
  for (RayBoxUnit& u : ray_box_units) u.attach_trace(trace, pid, gate);
  sorter.attach_trace(trace, pid, gate);
}

void SubdivisionUnit::busy_for(sim::Unit& unit, std::int64_t cycles) {
  if (cycles <= 0) return;
  ++pipeline_events_;
  const sc_core::sc_time d = clock_period_ * static_cast<double>(cycles);
  // Reported ahead, so the trace's busy signal rises now and falls when the wait ends.
  unit.trace_busy(sc_core::sc_time_stamp(), sc_core::sc_time_stamp() + d);
  sc_core::wait(d);
}

void SubdivisionUnit::u_process() {
  for (;;) {
    u_start_.read();
    const int total = job_.rows[0] + job_.rows[1];
    int done = 0;
    for (int h = 0; h < 2; ++h)
      for (int i = 0; i < job_.rows[static_cast<std::size_t>(h)]; ++i) {
        busy_for(bisect_u, share(job_.u_cycles, done + 1, total) - share(job_.u_cycles, done, total));
        ++done;
        ++pipeline_events_;
        to_v_[static_cast<std::size_t>(h)].write(i);
      }
  }
}

void SubdivisionUnit::v_process(int h) {
  BisectingUnit& unit = h == 0 ? bisect_v0 : bisect_v1;
  const std::size_t hs = static_cast<std::size_t>(h);
  for (;;) {
    const int i = to_v_[hs].read();  // row i of the u half has arrived
    const int rows = job_.rows[hs];
    busy_for(unit, share(job_.v_cycles[hs], i + 1, rows) - share(job_.v_cycles[hs], i, rows));
    if (job_.restore) {
      if (i + 1 == rows) {
        ++pipeline_events_;
        restore_done_.write(h);
      }
    } else {
      // Row i of both v halves: quadrants 2h (v low) and 2h + 1 (v high).
      pipeline_events_ += 2;
      to_box_rows_[2 * hs].write(i);
      to_box_rows_[2 * hs + 1].write(i);
    }
  }
}

// Box unit `n` serves quadrants n, n + N, ... (N box units) one box at a time, in digit
// order; each quadrant's rows wait in its FIFO while the unit is busy with another.
void SubdivisionUnit::box_process(int n) {
  BoxUnit& unit = box_units[static_cast<std::size_t>(n)];
  const int stride = static_cast<int>(box_units.size());
  for (;;)
    for (int q = n; q < 4; q += stride) {
      const std::size_t qs = static_cast<std::size_t>(q);
      for (bool last = false; !last;) {
        const int i = to_box_rows_[qs].read();
        const int rows = job_.rows[qs / 2];  // a quadrant has the rows of its u half
        last = i + 1 == rows;
        std::int64_t cycles = unit.row_cycles(job_.row_points[qs], i == 0, job_.divides[qs]);
        if (last) cycles += unit.compare_cycles();
        busy_for(unit, cycles);
        if (last) {
          ++pipeline_events_;
          to_ray_box_[qs].write(q);
        }
      }
    }
}

// Ray-box unit `n`: the boxes of quadrants n, n + N, ... in digit order.
void SubdivisionUnit::ray_box_process(int n) {
  RayBoxUnit& unit = ray_box_units[static_cast<std::size_t>(n)];
  const int stride = static_cast<int>(ray_box_units.size());
  for (;;)
    for (int q = n; q < 4; q += stride) {
      to_ray_box_[static_cast<std::size_t>(q)].read();
      busy_for(unit, unit.cycles());
      ++pipeline_events_;
      lanes_done_.write(q);
    }
}

std::int64_t SubdivisionUnit::schedule_job(const sc_core::sc_time& now) {
  // The processes above, replayed in cycles: each unit starts a row when the row has
  // arrived and the unit has finished its previous row. Every job starts with the whole
  // pipeline idle (the Controller waits for the previous job's end).
  // `events` counts what the processes would have cost (their waits and FIFO writes, as
  // pipeline_events counts them), for the skip savings (AT only).
  const bool memo = !any_unit_tracing();
  if (memo) {
    for (const ScheduleMemo& m : schedule_memo_) {
      if (!m.valid || m.lanes_elsewhere != lanes_elsewhere_ || !(m.job == job_)) continue;
      for (std::size_t h = 0; h < 2; ++h)
        for (std::size_t i = 0; i < static_cast<std::size_t>(job_.rows[h]); ++i)
          bisection_.v_row_end[h][i] = m.v_row_end[h][i];
      if (mode_ == TimingMode::at) process_events_ += m.events;
      return m.end;
    }
  }
  std::int64_t events = 1;  // the u_start write
  auto busy = [&](sim::Unit& unit, std::int64_t from, std::int64_t cycles) {
    if (cycles > 0) {
      ++events;
      if (unit.tracing())  // the times only for a trace (perf: a visible share of lt)
        unit.trace_busy(now + clock_period_ * static_cast<double>(from),
                        now + clock_period_ * static_cast<double>(from + cycles));
    }
    return from + cycles;
  };
  const int total = job_.rows[0] + job_.rows[1];
  EvenSplit u_rows(job_.u_cycles, total);
  std::int64_t t = 0;
  for (std::size_t h = 0; h < 2; ++h)
    for (int i = 0; i < job_.rows[h]; ++i) {
      t = busy(bisect_u, t, u_rows.next());
      u_row_end_[h][static_cast<std::size_t>(i)] = t;
      ++events;  // the row's FIFO write to its v unit
    }
  std::int64_t end = 0;
  std::array<std::int64_t, 4> box_free{}, ray_box_free{};  // when each unit is free again
  for (std::size_t h = 0; h < 2; ++h) {
    const int rows = job_.rows[h];
    if (rows == 0) continue;
    BisectingUnit& v_unit = h == 0 ? bisect_v0 : bisect_v1;
    std::int64_t v = 0;
    EvenSplit v_rows(job_.v_cycles[h], rows);
    for (int i = 0; i < rows; ++i) {
      const std::size_t is = static_cast<std::size_t>(i);
      v = busy(v_unit, std::max(u_row_end_[h][is], v), v_rows.next());
      bisection_.v_row_end[h][is] = v;
      events += job_.restore ? (i + 1 == rows ? 1 : 0) : 2;
    }
    if (job_.restore || lanes_elsewhere_) {  // no lanes here: the job ends with its rows
      end = std::max(end, v);
      continue;
    }
    // Quadrant q on box unit q mod N and ray-box unit q mod M, in digit order (as
    // box_process and ray_box_process take them).
    for (std::size_t q = 2 * h; q < 2 * h + 2; ++q) {
      const std::size_t n = q % box_units.size(), m = q % ray_box_units.size();
      BoxUnit& box = box_units[n];
      std::int64_t b = box_free[n];
      for (int i = 0; i < rows; ++i) {
        std::int64_t cycles = box.row_cycles(job_.row_points[q], i == 0, job_.divides[q]);
        if (i + 1 == rows) cycles += box.compare_cycles();
        b = busy(box, std::max(bisection_.v_row_end[h][static_cast<std::size_t>(i)], b), cycles);
      }
      box_free[n] = b;
      ray_box_free[m] = busy(ray_box_units[m], std::max(b, ray_box_free[m]), ray_box_units[m].cycles());
      end = std::max(end, ray_box_free[m]);
      events += 2;  // the box's and the ray-box test's FIFO writes
    }
  }
  if (mode_ == TimingMode::at) process_events_ += events;
  if (memo) {
    ScheduleMemo& m = schedule_memo_[schedule_memo_next_];
    schedule_memo_next_ = (schedule_memo_next_ + 1) % schedule_memo_.size();
    m.valid = true;
    m.job = job_;
    m.lanes_elsewhere = lanes_elsewhere_;
    m.end = end;
    m.events = events;
    for (std::size_t h = 0; h < 2; ++h)
      for (std::size_t i = 0; i < static_cast<std::size_t>(job_.rows[h]); ++i)
        m.v_row_end[h][i] = bisection_.v_row_end[h][i];
  }
  return end;
}

bool SubdivisionUnit::any_unit_tracing() const {
  if (bisect_u.tracing() || bisect_v0.tracing() || bisect_v1.tracing()) return true;
  for (const BoxUnit& u : box_units)
    if (u.tracing()) return true;
  for (const RayBoxUnit& u : ray_box_units)
    if (u.tracing()) return true;
  return false;
}

void SubdivisionUnit::configure(const SubdivisionOptions& options) {
  bisect_u.configure(options);
  bisect_v0.configure(options);
  bisect_v1.configure(options);
  for (BoxUnit& u : box_units) u.configure(options.arith, options.skip_polynomial);
  for (ScheduleMemo& m : schedule_memo_) m.valid = false;  // the units' cycles may change
}

void SubdivisionUnit::b_transport(::tlm::tlm_generic_payload& trans, sc_core::sc_time& delay) {
  SubdivisionRequest& r = sim::request_of<SubdivisionRequest>(trans);
  // test_quad's lanes take no time here (AT: the pipeline times them); it waits for its
  // sort itself.
  // A sort after lanes elsewhere is timed as in LT in either mode (its caller waits the
  // whole delay once), so a pool's PEs take the same steps in LT and AT.
  const bool caller_waits = r.kind == SubdivisionRequest::Kind::test_quad ||
                            (r.kind == SubdivisionRequest::Kind::sort && lanes_elsewhere_);
  if (mode_ == TimingMode::at && !caller_waits) {
    // AT: the request arrives at the caller's time; the unit's time passes here.
    sc_core::wait(delay);
    delay = sc_core::SC_ZERO_TIME;
  }
  switch (r.kind) {
    case SubdivisionRequest::Kind::subdivide: subdivide(r, delay); break;
    case SubdivisionRequest::Kind::restore: restore(r, delay); break;
    case SubdivisionRequest::Kind::box_test: box_test(r, delay); break;
    case SubdivisionRequest::Kind::divide: {
      // Stage division on bisect_u's divider before the patch is pushed and subdivided;
      // the previous job has ended (the Controller waited for its sort or restore).
      BisectRequest u{r.patch, true, r.out, nullptr};
      u.stage_division = true;
      const sc_core::sc_time start = delay;
      sim::transport(to_bisect_u, u, delay);
      bisect_u.trace_busy(sc_core::sc_time_stamp() + start, sc_core::sc_time_stamp() + delay);
      break;
    }
    case SubdivisionRequest::Kind::sort: sort(*r.sort, delay); break;
    case SubdivisionRequest::Kind::test_quad: test_quad(r, delay); break;
  }
  trans.set_response_status(::tlm::TLM_OK_RESPONSE);
}

// AT: the lanes of the last subdivide must be done first (the caller has waited its own
// time already).
void SubdivisionUnit::sort(SortRequest& s, sc_core::sc_time& delay) {
  if (mode_ == TimingMode::lt || lanes_elsewhere_) {
    // LT: the lanes end at job_end_ (the schedule of the last subdivide). Lanes elsewhere
    // (either mode): the caller has waited for them; its delay is its own.
    const sc_core::sc_time now = sc_core::sc_time_stamp();
    if (job_end_ > now + delay) delay = job_end_ - now;
    const sc_core::sc_time start = delay;
    sim::transport(to_sorter, s, delay);
    sorter.trace_busy(now + start, now + delay);
    return;
  }
  if (event_free_) {
    const sc_core::sc_time now = sc_core::sc_time_stamp();
    if (job_end_ > now) {
      ++pipeline_events_;
      sc_core::wait(job_end_ - now);
    }
  } else {
    for (int i = 0; i < 4; ++i) lanes_done_.read();
  }
  sim::transport(to_sorter, s, delay);
  sorter.trace_busy(sc_core::sc_time_stamp(), sc_core::sc_time_stamp() + delay);
}

void SubdivisionUnit::test_quad(SubdivisionRequest& r, sc_core::sc_time& delay) {
  SortRequest& s = *r.sort;
  // The arithmetic now, the lanes' time in the pipeline (schedule_job, or AT's
  // box_process/ray_box_process); the sort state follows the caller's time, and the sort
  // starts when both it and the last lane are done.
  for (std::size_t lane = 0; lane < 4; ++lane) {
    sc_core::sc_time unused = sc_core::SC_ZERO_TIME;
    lane_test(lane, (*r.lanes)[lane], *r.tester, unused, s.hits[lane]);
  }
  if (mode_ == TimingMode::lt) {
    delay += r.sort_state;
    sort(s, delay);
    return;
  }
  sc_core::wait(delay + r.sort_state);
  delay = sc_core::SC_ZERO_TIME;
  sort(s, delay);
}

void SubdivisionUnit::lane_test(std::size_t lane, const RationalPatch& patch,
                                const RayBoxTester& tester, sc_core::sc_time& delay,
                                RayBoxHit& hit, sc_core::sc_time* boxed) {
  BoxRequest b{&patch};
  sim::transport(to_box[lane % to_box.size()], b, delay);
  if (boxed) *boxed = delay;
  RayBoxRequest rb{&b.box, &tester};
  sim::transport(to_ray_box[lane % to_ray_box.size()], rb, delay);
  assign_hit(hit, rb.hit);
}

// Fig. 8: u first, then both v bisections at once; quadrant digit = 2 * u_half + v_half,
// as subpatches_of lays them out.
void SubdivisionUnit::subdivide(SubdivisionRequest& r, sc_core::sc_time& delay) {
  Quad& q = *r.quad;
  const sc_core::sc_time start = delay;  // LT: the caller's local time
  BisectRequest u{r.patch, true, &low_u_, &high_u_};
  sim::transport(to_bisect_u, u, delay);
  // A Bézier patch's halves are Bézier with the same weights: decided once for the three
  // bisections, as the golden subpatches_of does.
  const KernelPath path{u.work.bezier_path, u.work.polynomial_path};
  r.path = path;
  BisectRequest v0{&low_u_, false, &q[0], &q[1]};
  BisectRequest v1{&high_u_, false, &q[2], &q[3]};
  if (path.bezier) v0.known = v1.known = &path;
  sc_core::sc_time d0 = delay, d1 = delay;
  sim::transport(to_bisect_v0, v0, d0);
  sim::transport(to_bisect_v1, v1, d1);
  // The request returns at once; the pipeline takes the time (LT and event-free AT: its
  // schedule, which the sort waits for; AT: the processes).
  delay = start;
  job_.restore = false;
  job_.rows = {low_u_.count_u, high_u_.count_u};
  job_.u_cycles = u.cycles;
  job_.v_cycles = {v0.cycles, v1.cycles};
  for (std::size_t i = 0; i < 4; ++i) {
    job_.row_points[i] = q[i].count_v;
    job_.divides[i] = box_units[0].divides(q[i]);  // the same rule in every box unit
  }
  lanes_elsewhere_ = r.lanes_elsewhere;
  if (mode_ == TimingMode::lt || lanes_elsewhere_) {
    // LT from the caller's local time; AT with the lanes elsewhere from now (the rows'
    // times are the schedule's in either mode: the pool's lanes wait for them).
    const sc_core::sc_time origin = sc_core::sc_time_stamp() + start;
    if (mode_ == TimingMode::at) ++jobs_;
    job_end_ = origin + clock_period_ * static_cast<double>(schedule_job(origin));
    bisection_.origin = origin;
    bisection_.rows = job_.rows;
    r.schedule = &bisection_;
    return;
  }
  ++jobs_;
  if (event_free_) {
    const sc_core::sc_time now = sc_core::sc_time_stamp();
    job_end_ = now + clock_period_ * static_cast<double>(schedule_job(now));
    return;
  }
  ++pipeline_events_;
  u_start_.write(0);
}

// subpatch_of: the u half of the digit, then its v half, on the v unit of that u half.
void SubdivisionUnit::restore(SubdivisionRequest& r, sc_core::sc_time& delay) {
  lanes_elsewhere_ = false;
  const bool u_high = (r.digit & 2) != 0;
  const bool v_high = (r.digit & 1) != 0;
  RationalPatch& half = u_high ? high_u_ : low_u_;
  const sc_core::sc_time start = delay;  // LT: the caller's local time
  BisectRequest u{r.patch, true, u_high ? nullptr : &half, u_high ? &half : nullptr};
  sim::transport(to_bisect_u, u, delay);
  r.path = KernelPath{u.work.bezier_path, u.work.polynomial_path};
  BisectRequest v{&half, false, v_high ? nullptr : r.out, v_high ? r.out : nullptr};
  sim::transport(u_high ? to_bisect_v1 : to_bisect_v0, v, delay);
  // The v unit starts on the first row of the half; the request ends with its last.
  delay = mode_ == TimingMode::lt ? start : sc_core::SC_ZERO_TIME;
  const std::size_t h = u_high ? 1 : 0;
  job_.restore = true;
  job_.rows = {0, 0};
  job_.rows[h] = half.count_u;
  job_.u_cycles = u.cycles;
  job_.v_cycles = {0, 0};
  job_.v_cycles[h] = v.cycles;
  if (mode_ == TimingMode::lt) {
    delay += clock_period_ * static_cast<double>(schedule_job(sc_core::sc_time_stamp() + start));
    return;
  }
  ++jobs_;
  if (event_free_) {
    const std::int64_t end = schedule_job(sc_core::sc_time_stamp());
    if (end > 0) {
      ++pipeline_events_;
      sc_core::wait(clock_period_ * static_cast<double>(end));
    }
    return;
  }
  ++pipeline_events_;
  u_start_.write(0);
  restore_done_.read();
}

void SubdivisionUnit::box_test(SubdivisionRequest& r, sc_core::sc_time& delay) {
  const std::size_t lane = static_cast<std::size_t>(r.lane);
  const sc_core::sc_time start = delay;
  sc_core::sc_time boxed;
  lane_test(lane, *r.patch, *r.tester, delay, r.hit, &boxed);
  // The root box test: the caller waits `delay` (LT: its local time); the units are busy
  // in that window.
  const sc_core::sc_time now = sc_core::sc_time_stamp();
  box_units[lane % box_units.size()].trace_busy(now + start, now + boxed);
  ray_box_units[lane % ray_box_units.size()].trace_busy(now + boxed, now + delay);
}

}  // namespace rbsim::tlm
