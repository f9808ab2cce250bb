// The swap model checked before it is answered (issue 22 item 4): a caller thread that
// works like the Controller (its own work as local time, a stack operation, LT through a
// quantum keeper, AT synchronised after every operation) runs a hand-computed schedule of
// pushes, pops, background spills, a blocking spill, watermark prefetch fills and a demand
// fill queued behind them on the shared off-chip port; every step's stall cycles and the
// caller's time after it must come out as the table says, in lt and in at.
#include <cstdint>
#include <iterator>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <systemc>
#include <tlm_utils/tlm_quantumkeeper.h>

#include "tlm/stacks/offchip_memory.h"
#include "tlm/stacks/path_stack.h"

// The asan preset: LeakSanitizer's tracer crashes (signal 11 while it stops the world)
// at the exit of this binary's LT tests, after they passed; the cause is not found yet
// (SystemC coroutine stacks are the suspect). Leak checking is off for this binary only.
extern "C" const char* __asan_default_options();
extern "C" const char* __asan_default_options() { return "detect_leaks=0"; }

namespace rbsim::tlm {
namespace {

const ArithFormat kFp64{};
const sc_core::sc_time kPeriod(50.0, sc_core::SC_NS);  // 20 MHz

// Off-chip latency 10 cycles, 4 bytes per cycle. Path entries of path_length 4 in fp64 are
// 1 digit byte + 3 + 8 = 12 bytes: a burst of one entry takes 10 + 12 / 4 = 13 cycles, of a
// block of two 10 + 24 / 4 = 16 cycles.
const OffchipMemoryParams kMemory{1 << 16, 10, 4};

// StackParams{onchip_entries, block_entries, high_watermark, low_watermark, offchip_base}.
// A: prefetching, a free slot above the high watermark (its spills run in the background).
const StackParams kStackA{4, 2, 3, 2, 0};
// B: 2 entries, blocks of 1, on demand only: every spill needs the slot it frees (stalls).
const StackParams kStackB{2, 1, 2, 0, 4096};

// pop = top then pop, as the Controller pops a path entry; top = a read of the top alone,
// as the Controller reads the control-point top a restore starts from, right after its pops;
// drop = a pop alone, as the Controller pops control points (it reads none of them).
enum class Op { push, pop, top, drop };

struct Step {
  int work;  // cycles of the caller's own work before the operation
  char stack;  // 'A' or 'B'
  Op op;
  int entry;  // the entry pushed, or the one the pop must return
  std::int64_t stall;  // expected: cycles this operation waited for a burst
  std::int64_t time;   // expected: the caller's cycle after the operation
};

// t = the cycle the operation issues (previous time + work); port = the off-chip port's
// bursts (one at a time, first come first served); A[...] / B[...] = entries on chip.
const Step kSchedule[] = {
    {0, 'A', Op::push, 1, 0, 0},  // A[1]
    {0, 'A', Op::push, 2, 0, 0},  // A[1 2]
    {0, 'A', Op::push, 3, 0, 0},  // A[1 2 3]
    // t 0: A holds 3 = high watermark: spill {1 2}, port 0..16, in the background (the
    // pushed entry takes the 4th slot). A[3 4], 2 off chip.
    {0, 'A', Op::push, 4, 0, 0},
    {2, 'B', Op::push, 1, 0, 2},  // t 2: B[1]
    {0, 'B', Op::push, 2, 0, 2},  // B[1 2]
    // t 2: B holds 2 = high watermark = capacity: spill {1} waits for the port (free at
    // 16), runs 16..16+13 = 29, and the push waits for its slot: stall 29 - 2 = 27.
    {0, 'B', Op::push, 3, 27, 29},
    // t 29 + 5 = 34: pop 4 leaves A[3], 1 < low watermark 2, 2 off chip: prefetch {1 2},
    // port free (29) so 34..34+16 = 50, in the background. A[1 2 3], 1 and 2 arrive at 50.
    {5, 'A', Op::pop, 4, 0, 34},
    {10, 'A', Op::pop, 3, 0, 44},  // t 44: 3 was pushed, on chip: A[1 2], 2 not < 2
    {0, 'B', Op::pop, 3, 0, 44},   // B[2]
    {0, 'B', Op::pop, 2, 0, 44},   // B[]
    // t 44: B is empty with 1 off chip: demand fill {1}; the port is busy with A's
    // prefetch until 50: 50..50+13 = 63, stall 63 - 44 = 19.
    {0, 'B', Op::pop, 1, 19, 63},
    {0, 'A', Op::pop, 2, 0, 63},  // t 63: 2 arrived at 50: no stall
    {0, 'A', Op::pop, 1, 0, 63},  // A[]
    {0, 'A', Op::push, 5, 0, 63},  // A[5]
    {0, 'A', Op::push, 6, 0, 63},  // A[5 6]
    {0, 'A', Op::push, 7, 0, 63},  // A[5 6 7]
    // t 63: spill {5 6} in the background, port 63..79. A[7 8].
    {0, 'A', Op::push, 8, 0, 63},
    // t 63: pop 8 leaves A[7]: prefetch {5 6}, port free at 79: 79..95. A[5 6 7].
    {0, 'A', Op::pop, 8, 0, 63},
    {4, 'A', Op::pop, 7, 0, 67},  // t 67: A[5 6]
    // t 67 + 8 = 75: 6 arrives at 95: stall 95 - 75 = 20 (of the fill's 16 + 16 queued
    // behind the spill, 12 were hidden behind the caller's work).
    {8, 'A', Op::pop, 6, 20, 95},
    {0, 'A', Op::pop, 5, 0, 95},  // A[]
};
// Per stack: A stalls 20 (its spills and the first prefetch are hidden), B 27 + 19 = 46.
// When LT stalled for every burst it charged A 16 + 16 + 16 + 16 = 64 and B 13 + 13 = 26.

// The stack-caching study's 2-entry control-point stack (docs/dse.md), on the Controller's
// pattern: pops, then at once the top read of the restore. Low watermark 1 fills when the
// pop empties the chip, and the top waits for that block in full, as for a demand fill:
// the same stalls with low watermark 0 (kTwoEntries vs kTwoEntriesOnDemand).
const StackParams kTwoEntries{2, 1, 2, 1, 0};
const StackParams kTwoEntriesOnDemand{2, 1, 2, 0, 0};
const Step kPopThenTop[] = {
    {0, 'A', Op::push, 1, 0, 0},
    {0, 'A', Op::push, 2, 0, 0},
    // t 0: 2 on chip = high watermark = capacity: spill {1}, 0..13, the push waits: 13.
    {0, 'A', Op::push, 3, 13, 13},
    {20, 'A', Op::pop, 3, 0, 33},  // t 33: A[2], 1 not < 1
    // t 53: A[]: with low watermark 1, 0 < 1: prefetch {1}, 53..66 (without: nothing yet).
    {20, 'A', Op::pop, 2, 0, 53},
    // t 53: the top is 1: it arrives at 66 (prefetch) or is filled on demand 53..66: 13.
    {0, 'A', Op::top, 1, 13, 66},
};
// One entry more and low watermark 2: the pop that leaves one entry prefetches the next,
// which is on chip by the time the caller needs it.
const StackParams kThreeEntries{3, 1, 3, 2, 0};
const Step kPopThenTopThreeEntries[] = {
    {0, 'A', Op::push, 1, 0, 0},
    {0, 'A', Op::push, 2, 0, 0},
    {0, 'A', Op::push, 3, 0, 0},
    {0, 'A', Op::push, 4, 13, 13},  // t 0: spill {1}, the push waits 13. A[2 3 4]
    {20, 'A', Op::pop, 4, 0, 33},   // t 33: A[2 3], 2 not < 2
    // t 53: A[2]: 1 < 2: prefetch {1}, 53..66, in the background. A[1 2].
    {20, 'A', Op::pop, 3, 0, 53},
    {0, 'A', Op::top, 2, 0, 53},    // t 53: the top 2 was pushed: no stall
    {20, 'A', Op::pop, 2, 0, 73},   // t 73: A[1], 1 arrived at 66
    {0, 'A', Op::top, 1, 0, 73},
};

// Two prefetches in flight, then a push: each prefetched entry waits for its own block, and
// the pushed entry for none (AT once kept one arrival, the latest, for every prefetched
// entry, and counted entries pushed after them as prefetched).
const StackParams kBlocksOfOne{4, 1, 3, 2, 0};
const Step kPushAfterPrefetches[] = {
    {0, 'A', Op::push, 1, 0, 0},
    {0, 'A', Op::push, 2, 0, 0},
    {0, 'A', Op::push, 3, 0, 0},
    {0, 'A', Op::push, 4, 0, 0},  // spill {1} in the background, port 0..13. A[2 3 4]
    {0, 'A', Op::push, 5, 0, 0},  // spill {2}, port 13..26. A[3 4 5]
    {0, 'A', Op::pop, 5, 0, 0},   // A[3 4]
    {0, 'A', Op::pop, 4, 0, 0},   // A[3]: 1 < 2: prefetch {2}, port 26..39. A[2 3]
    {0, 'A', Op::pop, 3, 0, 0},   // A[2]: prefetch {1}, port 39..52. A[1 2]
    {0, 'A', Op::pop, 2, 39, 39},  // t 0: 2 arrives at 39: stall 39. A[1]
    {0, 'A', Op::push, 6, 0, 39},  // A[1 6]
    {0, 'A', Op::top, 6, 0, 39},   // 6 was pushed: no stall (not 52 - 39 = 13)
    {0, 'A', Op::pop, 6, 0, 39},   // A[1]
    {0, 'A', Op::pop, 1, 13, 52},  // t 39: 1 arrives at 52: stall 13
};

// The end of a ray (issue 22 item 4): the traversal finds no pending path entry and drains
// the control-point stack, popping entries it does not read. Three entries, blocks of one,
// low watermark 2 (the study's 3-entry prefetch), then the next ray's pushes. A pop reads
// nothing, so it does not wait for a prefetched entry still on its way; the dropped block
// still holds the port, and the next spill queues behind it.
const StackParams kThreeEntriesOnDemand{3, 1, 3, 0, 0};
const StackParams kThreeEntriesDrop{3, 1, 3, 0, 0, EmptyPop::drop};
// Every variant starts so: a ray's pushes, then the first pop of the drain.
const Step kDrainStart[] = {
    {0, 'A', Op::push, 1, 0, 0},
    {0, 'A', Op::push, 2, 0, 0},
    {0, 'A', Op::push, 3, 0, 0},
    {0, 'A', Op::push, 4, 13, 13},  // t 0: spill {1}, port 0..13, the push waits. A[2 3 4]
    {20, 'A', Op::drop, 4, 0, 33},  // t 33: A[2 3], 2 not < 2
};
const Step kDrainPrefetch[] = {
    // t 33: A[2]: 1 < 2, 1 off chip: prefetch {1}, port 33..46, in the background. A[1 2]
    {0, 'A', Op::drop, 3, 0, 33},
    {0, 'A', Op::drop, 2, 0, 33},  // A[1]
    // t 33: 1 arrives at 46, but the pop reads nothing: no stall. A[]
    // (the model once waited here: stall 13, then it was a demand fill in all but name.)
    {0, 'A', Op::drop, 1, 0, 33},
    {5, 'A', Op::push, 5, 0, 38},  // t 38: the next ray. A[5]
    {0, 'A', Op::push, 6, 0, 38},
    {0, 'A', Op::push, 7, 0, 38},
    // t 38: spill {5} waits for the port (the dropped prefetch holds it until 46): 46..59,
    // the push waits for its slot: stall 59 - 38 = 21. A[6 7 8]
    {0, 'A', Op::push, 8, 21, 59},
    {10, 'A', Op::pop, 8, 0, 69},
};
// On demand: the last pop finds the chip empty and reads its block back (13).
const Step kDrainOnDemand[] = {
    {0, 'A', Op::drop, 3, 0, 33},
    {0, 'A', Op::drop, 2, 0, 33},    // A[]
    {0, 'A', Op::drop, 1, 13, 46},   // t 33: demand fill {1}, 33..46
    {5, 'A', Op::push, 5, 0, 51},
    {0, 'A', Op::push, 6, 0, 51},
    {0, 'A', Op::push, 7, 0, 51},
    {0, 'A', Op::push, 8, 13, 64},   // t 51: spill {5}, 51..64
    {10, 'A', Op::pop, 8, 0, 74},
};
// On demand with empty_pop drop: the last pop moves the off-chip pointer, no burst.
const Step kDrainOnDemandDrop[] = {
    {0, 'A', Op::drop, 3, 0, 33},
    {0, 'A', Op::drop, 2, 0, 33},
    {0, 'A', Op::drop, 1, 0, 33},    // t 33: 1 is dropped off chip, unread
    {5, 'A', Op::push, 5, 0, 38},
    {0, 'A', Op::push, 6, 0, 38},
    {0, 'A', Op::push, 7, 0, 38},
    {0, 'A', Op::push, 8, 13, 51},   // t 38: spill {5}, the port is free: 38..51
    {10, 'A', Op::pop, 8, 0, 61},
};
// Stalls: prefetch 13 + 21 = 34 (the ray ends at 33), on demand 13 + 13 + 13 = 39 (at 46);
// with the pop that waited, the prefetch gave 39 too: the stack-caching study's "prefetch
// gains nothing" (NIST FTC-06 at depth 16, 3 entries: stalls 96 215 either way, the port's
// busy cycles; 48 435 with the fix); on demand with drop 13 + 13 = 26 (two bursts).

PathEntry entry_of(int i) {
  PathEntry e;
  e.digits = static_cast<std::uint64_t>(i);
  e.ndigits = 1;
  e.depth = i;
  e.pl = 3;
  e.t_near = 0.25 * i;
  return e;
}

struct Record {
  std::int64_t stall = 0;
  std::int64_t time = 0;
  bool same_entry = true;
};

std::int64_t cycles_of(const sc_core::sc_time& t) {
  return static_cast<std::int64_t>(t / kPeriod + 0.5);
}

// The caller: runs a schedule the way the Controller drives its stacks (stack_op/advance).
struct ScheduleBench : sc_core::sc_module {
  SC_HAS_PROCESS(ScheduleBench);
  OffchipMemory memory;
  PathStack a, b;
  TimingMode mode;
  std::vector<Step> schedule;
  std::vector<Record> records;
  tlm_utils::tlm_quantumkeeper qk;

  ScheduleBench(sc_core::sc_module_name name, TimingMode timing, const StackParams& params_a,
                const StackParams& params_b, std::vector<Step> steps)
      : sc_core::sc_module(name),
        memory("memory", kMemory, kPeriod),
        a("a", params_a, kPeriod),
        b("b", params_b, kPeriod),
        mode(timing),
        schedule(std::move(steps)) {
    a.memory.bind(memory.socket);
    b.memory.bind(memory.socket);
    SC_THREAD(run);
  }

  void run() {
    tlm_utils::tlm_quantumkeeper::set_global_quantum(kPeriod * 1e6);
    qk.reset();
    a.configure(4, 12, kFp64);
    b.configure(4, 12, kFp64);
    std::vector<std::uint8_t> bytes(a.entry_bytes());
    for (const Step& step : schedule) {
      qk.inc(kPeriod * static_cast<double>(step.work));
      if (mode == TimingMode::at) qk.sync();
      PathStack& s = step.stack == 'A' ? a : b;
      const std::int64_t stalls_before = s.stats().scalar("stall_cycles");
      sc_core::sc_time d = qk.get_local_time();
      Record r;
      if (step.op == Op::push) {
        encode_path_entry(entry_of(step.entry), 4, kFp64, s.push_slot(d));
      } else if (step.op == Op::drop) {
        s.pop(d);
      } else {
        r.same_entry = decode_path_entry(s.top_entry(d), 4, kFp64) == entry_of(step.entry);
        if (step.op == Op::pop) s.pop(d);
      }
      qk.set(d);
      if (mode == TimingMode::at || qk.need_sync()) qk.sync();
      r.stall = s.stats().scalar("stall_cycles") - stalls_before;
      r.time = cycles_of(qk.get_current_time());
      records.push_back(r);
    }
    qk.sync();
  }
};

// Runs `steps` on stacks A and B (sharing one port) and checks every step against its row.
std::unique_ptr<ScheduleBench> run_schedule(TimingMode mode, const StackParams& a,
                                            const StackParams& b, const std::vector<Step>& steps) {
  const std::size_t N = steps.size();
  auto bench = std::make_unique<ScheduleBench>("bench", mode, a, b, steps);
  sc_core::sc_start();
  EXPECT_EQ(bench->records.size(), N);
  for (std::size_t i = 0; i < N && i < bench->records.size(); ++i) {
    static const char* const kOps[] = {" push ", " pop ", " top ", " drop "};
    SCOPED_TRACE("step " + std::to_string(i + 1) + ": " + steps[i].stack +
                 kOps[static_cast<int>(steps[i].op)] + std::to_string(steps[i].entry));
    EXPECT_EQ(bench->records[i].stall, steps[i].stall);
    EXPECT_EQ(bench->records[i].time, steps[i].time);
    EXPECT_TRUE(bench->records[i].same_entry);
  }
  return bench;
}
template <std::size_t N>
std::unique_ptr<ScheduleBench> run_schedule(TimingMode mode, const StackParams& a,
                                            const StackParams& b, const Step (&steps)[N]) {
  return run_schedule(mode, a, b, std::vector<Step>(steps, steps + N));
}

void expect_schedule(TimingMode mode) {
  const auto bench = run_schedule(mode, kStackA, kStackB, kSchedule);
  const sim::stats::Group& a = bench->a.stats();
  const sim::stats::Group& b = bench->b.stats();
  EXPECT_EQ(a.scalar("stall_cycles"), 20);
  EXPECT_EQ(b.scalar("stall_cycles"), 46);
  EXPECT_EQ(a.scalar("spills"), 2);
  EXPECT_EQ(a.scalar("fills"), 2);
  EXPECT_EQ(a.scalar("misses"), 0);  // both fills were prefetches
  EXPECT_EQ(b.scalar("spills"), 1);
  EXPECT_EQ(b.scalar("fills"), 1);
  EXPECT_EQ(b.scalar("misses"), 1);
  // The port was busy 16 + 13 + 16 + 13 + 16 + 16 = 90 cycles.
  EXPECT_EQ(bench->memory.stats().scalar("busy_cycles"), 90);
}

// SystemC elaborates once per process: ctest runs each TEST in its own (rbsim_add_gtest).
TEST(SwapSchedule, LtReproducesTheHandComputedStalls) { expect_schedule(TimingMode::lt); }
TEST(SwapSchedule, AtReproducesTheHandComputedStalls) { expect_schedule(TimingMode::at); }

void expect_pop_then_top(TimingMode mode, const StackParams& params, std::int64_t fills,
                         std::int64_t misses) {
  const auto bench = run_schedule(mode, params, kStackB, kPopThenTop);
  EXPECT_EQ(bench->a.stats().scalar("stall_cycles"), 26);
  EXPECT_EQ(bench->a.stats().scalar("fills"), fills);
  EXPECT_EQ(bench->a.stats().scalar("misses"), misses);
}
TEST(SwapSchedule, LowWatermarkOneOfTwoEntriesStallsAsADemandFillLt) {
  expect_pop_then_top(TimingMode::lt, kTwoEntries, 1, 0);
}
TEST(SwapSchedule, LowWatermarkOneOfTwoEntriesStallsAsADemandFillAt) {
  expect_pop_then_top(TimingMode::at, kTwoEntries, 1, 0);
}
TEST(SwapSchedule, TwoEntriesOnDemandLt) {
  expect_pop_then_top(TimingMode::lt, kTwoEntriesOnDemand, 1, 1);  // a miss
}
TEST(SwapSchedule, ThreeEntriesLowWatermarkTwoHideTheFill) {
  const auto bench = run_schedule(TimingMode::lt, kThreeEntries, kStackB, kPopThenTopThreeEntries);
  EXPECT_EQ(bench->a.stats().scalar("stall_cycles"), 13);  // the spill alone
  EXPECT_EQ(bench->a.stats().scalar("fills"), 1);
  EXPECT_EQ(bench->a.stats().scalar("misses"), 0);
}

void expect_push_after_prefetches(TimingMode mode) {
  const auto bench = run_schedule(mode, kBlocksOfOne, kStackB, kPushAfterPrefetches);
  EXPECT_EQ(bench->a.stats().scalar("stall_cycles"), 52);
  EXPECT_EQ(bench->a.stats().scalar("fills"), 2);
  EXPECT_EQ(bench->a.stats().scalar("misses"), 0);
}
TEST(SwapSchedule, EachPrefetchedEntryWaitsForItsOwnBlockLt) {
  expect_push_after_prefetches(TimingMode::lt);
}
TEST(SwapSchedule, EachPrefetchedEntryWaitsForItsOwnBlockAt) {
  expect_push_after_prefetches(TimingMode::at);
}

// `fills` bursts of 13 cycles besides the two spills.
template <std::size_t N>
void expect_drain(TimingMode mode, const StackParams& params, const Step (&tail)[N],
                  std::int64_t stalls, std::int64_t fills, std::int64_t misses) {
  std::vector<Step> steps(std::begin(kDrainStart), std::end(kDrainStart));
  steps.insert(steps.end(), std::begin(tail), std::end(tail));
  const auto bench = run_schedule(mode, params, kStackB, steps);
  EXPECT_EQ(bench->a.stats().scalar("stall_cycles"), stalls);
  EXPECT_EQ(bench->a.stats().scalar("fills"), fills);
  EXPECT_EQ(bench->a.stats().scalar("misses"), misses);
  EXPECT_EQ(bench->memory.stats().scalar("busy_cycles"), 13 * (2 + fills));
}
TEST(SwapSchedule, APopDoesNotWaitForItsPrefetchedEntryLt) {
  expect_drain(TimingMode::lt, kThreeEntries, kDrainPrefetch, 34, 1, 0);
}
TEST(SwapSchedule, APopDoesNotWaitForItsPrefetchedEntryAt) {
  expect_drain(TimingMode::at, kThreeEntries, kDrainPrefetch, 34, 1, 0);
}
TEST(SwapSchedule, ADrainOnDemandFillsTheLastEntryLt) {
  expect_drain(TimingMode::lt, kThreeEntriesOnDemand, kDrainOnDemand, 39, 1, 1);
}
TEST(SwapSchedule, ADrainOnDemandFillsTheLastEntryAt) {
  expect_drain(TimingMode::at, kThreeEntriesOnDemand, kDrainOnDemand, 39, 1, 1);
}
TEST(SwapSchedule, ADrainOnDemandWithDropReadsNothingLt) {
  expect_drain(TimingMode::lt, kThreeEntriesDrop, kDrainOnDemandDrop, 26, 0, 0);
}
TEST(SwapSchedule, ADrainOnDemandWithDropReadsNothingAt) {
  expect_drain(TimingMode::at, kThreeEntriesDrop, kDrainOnDemandDrop, 26, 0, 0);
}

}  // namespace
}  // namespace rbsim::tlm
