// SwapStack: the swap/cache logic shared by ControlPointStack and PathStack (Fig. 7's two
// stacks). The chip holds the top `onchip_entries` entries; older entries live in
// OffchipMemory at offchip_base + index * entry_bytes (index 0 = bottom of the stack).
//
// Policy (all counts in entries, see StackParams):
//   push: when the chip already holds high_watermark entries, the bottom block_entries
//         on-chip entries are written to off-chip memory in one burst (a spill).
//   pop/top on an empty chip with entries off chip: the top-most block is read back first
//         (a demand fill, a miss); otherwise the access is an on-chip hit. A pop reads
//         nothing: it never waits for a prefetched entry still on its way (top does).
//   pop:  leaving fewer than low_watermark entries on chip with entries off chip reads one
//         block back ahead of need (a prefetch fill). low_watermark 0 = fills on demand only.
//         low_watermark 1 fills when the pop empties the chip, so the next top or pop (the
//         Controller reads the control-point top right after its pops) waits for the whole
//         block as for a demand fill: a prefetch hides latency only from low_watermark 2 on.
//   spill recompute / preorder (the control-point stack's arch key): a spill drops its
//         block, no burst (preorder drops every push); the caller rebuilds a dropped top
//         before reading it (top_dropped, rebuilt_slot), and a pop of one reads nothing.
// Spilled and filled bytes really travel through the TLM socket, so the off-chip image is
// what a pop returns. Watermark-triggered bursts run in the background on the memory port,
// in LT as in AT (both time them from the caller's local time, sc_time_stamp() + delay, and
// the port's occupancy; a stack's only caller is its unit's Controller, so the local times
// of its calls are ordered): a spill stalls the push only when the pushed entry has no free
// slot until the block has left (high_watermark == onchip_entries), a prefetch fill stalls
// only an access that reaches one of its entries before the block has arrived; demand fills
// always stall. (LT once stalled for every burst, so a prefetch could never gain in lt runs,
// the default of the stack-caching study; test_swap_schedule.cpp checks the schedule.)
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>

#include "engine/trace_result.h"
#include "config/arch_params.h"
#include "golden/number.h"
#include "sim/stats.h"

namespace rbsim::tlm {

// The Controller's view of a stack: LT interface-method calls that annotate `delay` (the
// caller synchronises through its quantum keeper, as with b_transport).
class StackIf : public virtual sc_core::sc_interface {
 public:
  // Drops every entry without traffic: a new root patch resets the stack pointers (the
  // golden algorithm abandons its stacks when a `first`/`any` hit ends the search).
  virtual void reset() = 0;
  // Spills, fills, off-chip bytes and stall cycles so far (the stack's own counters).
  virtual StackTraffic traffic() const = 0;
  virtual void push(const std::uint8_t* entry, sc_core::sc_time& delay) = 0;
  // push() whose entry the caller writes in place: the returned entry_bytes() bytes are
  // the new top entry, valid until the next operation on the stack. They hold stale bytes
  // of earlier entries: the caller writes all of them (they are what a spill sends off
  // chip). A cp entry is ~700 bytes: encoding it elsewhere and copying it in was a visible
  // share of an lt frame.
  virtual std::uint8_t* push_slot(sc_core::sc_time& delay) = 0;
  // Copies the top entry (entry_bytes()) to `entry` (stack must not be empty).
  virtual void top(std::uint8_t* entry, sc_core::sc_time& delay) = 0;
  // top() read in place: the top entry, valid until the next operation on the stack.
  virtual const std::uint8_t* top_entry(sc_core::sc_time& delay) = 0;
  virtual void pop(sc_core::sc_time& delay) = 0;
  virtual std::size_t depth() const = 0;
  virtual std::size_t entry_bytes() const = 0;
};

// Numbers of stack entries in the datapath's format (arith.format, number.h): fp64 as an
// IEEE binary64, fp32 as a binary32, fixed as the raw two's-complement integer
// (value = raw * 2^-frac_bits) in ceil((int_bits + frac_bits + 1) / 8) bytes, all
// little-endian. Values the format's kernels computed are exactly representable, so their
// encoding is lossless; any other double (the root patch, a t_near widened in double) is
// rounded into the format first (entry_number_round), which is also what decode returns.
struct EntryNumbers {
  enum class Rounding { nearest, down };
  ArithFormat format;

  // Bytes per number of `format` (validates a fixed format; throws std::invalid_argument).
  static int bytes_of(const ArithFormat& format);
  int bytes() const { return bytes_of(format); }
  // The value an entry holds for x: fp64 x; fp32 the nearest float (ties to even, as
  // number.h's load; overflow gives +-inf); fixed the nearest raw (ties to even; down:
  // floor) saturated to +-(2^(int_bits + frac_bits) - 1), NaN as 0. Counts no range
  // events (the golden counters must not see the stack's encoding).
  double round(double x, Rounding mode = Rounding::nearest) const;
  // Writes round(x, mode) in bytes() bytes; returns the position after it.
  std::uint8_t* encode(double x, std::uint8_t* out, Rounding mode = Rounding::nearest) const;
  double decode(const std::uint8_t* in) const;
};

class SwapStack : public sc_core::sc_module, public virtual StackIf {
 public:
  // `role` names the kind of stack in its stats group (sim::stats::Group::role).
  SwapStack(sc_core::sc_module_name name, const StackParams& params,
            sc_core::sc_time clock_period, const char* role);

  tlm_utils::simple_initiator_socket<SwapStack> memory;  // to OffchipMemory

  // Sets the entry size for the next patch; the stack must be empty.
  void set_entry_bytes(std::size_t bytes);
  void reset() override;
  StackTraffic traffic() const override;

  void push(const std::uint8_t* entry, sc_core::sc_time& delay) override;
  std::uint8_t* push_slot(sc_core::sc_time& delay) override;
  void top(std::uint8_t* entry, sc_core::sc_time& delay) override;
  const std::uint8_t* top_entry(sc_core::sc_time& delay) override;
  void pop(sc_core::sc_time& delay) override;
  std::size_t depth() const override { return onchip_count_ + offchip_count_; }
  std::size_t entry_bytes() const override { return entry_bytes_; }

  std::size_t onchip_depth() const { return onchip_count_; }
  // Entries below the on-chip ones: off chip (spill store), or dropped (recompute and
  // preorder: nothing is kept of them here; their caller rebuilds them).
  std::size_t offchip_depth() const { return offchip_count_; }
  const StackParams& params() const { return params_; }
  const sim::stats::Group& stats() const { return stats_; }

  // spill recompute / preorder: the top entry was dropped (its caller rebuilds it first).
  bool top_dropped() const {
    return params_.spill != CpSpill::store && onchip_count_ == 0 && offchip_count_ > 0;
  }
  // How many of the rebuilt entries below the on-chip ones the chip takes back (a block,
  // as a fill brings; preorder none).
  std::size_t rebuild_room() const;
  // Takes back the next rebuilt dropped entry (the lowest first) on top of the on-chip
  // ones: the returned entry_bytes() bytes, which the caller writes, as push_slot's.
  std::uint8_t* rebuilt_slot();

 private:
  // Makes the top entry on-chip: a hit, or a miss served by a demand fill.
  void access_top(const char* what, sc_core::sc_time& delay);
  // A new top entry on chip (its slot); counts nothing but the on-chip depth.
  std::uint8_t* push_onchip();
  void spill(sc_core::sc_time& delay);
  void fill(std::size_t entries, sc_core::sc_time& delay, bool prefetch);
  // One burst issued at `delay`; returns its completion, relative to now.
  sc_core::sc_time transfer(::tlm::tlm_command command, std::uint64_t address,
                            std::uint8_t* data, std::size_t bytes, sc_core::sc_time delay);
  // The caller waits until `done` (relative to now) when that is later than `delay`.
  void stall_until(sc_core::sc_time done, sc_core::sc_time& delay);

  StackParams params_;
  sc_core::sc_time clock_period_;
  std::size_t entry_bytes_ = 0;
  // The on-chip entries back to back, oldest first, in the first onchip_count_ *
  // entry_bytes_ bytes (one buffer: an allocation per entry was a visible share of an lt
  // frame). The buffer only grows: a pop or reset keeps its bytes, so a push writes its
  // entry without first zeroing it.
  std::vector<std::uint8_t> onchip_;
  std::size_t onchip_count_ = 0;
  std::size_t offchip_count_ = 0;
  std::vector<std::uint8_t> burst_;  // reused burst buffer
  // When each on-chip entry is on chip (absolute; parallel to onchip_): a prefetched block's
  // arrival, zero for pushed entries and for demand-filled ones (the caller waited for them).
  std::vector<sc_core::sc_time> ready_;
  std::vector<std::uint8_t> dropped_slot_;  // preorder: a pushed entry's bytes, never read

 protected:
  sim::stats::Group stats_;
  sim::stats::Scalar pushes_{stats_, "pushes", "count", "entries pushed"};
  sim::stats::Scalar pops_{stats_, "pops", "count", "entries popped"};
  sim::stats::Scalar max_depth_{stats_, "max_depth", "entry", "deepest stack (chip + off-chip)"};
  sim::stats::Scalar max_onchip_depth_{stats_, "max_onchip_depth", "entry", "most entries on chip"};
  sim::stats::Scalar onchip_hits_{stats_, "onchip_hits", "count", "pops and tops served on chip"};
  sim::stats::Scalar misses_{stats_, "misses", "count", "pops and tops that waited for a demand fill"};
  sim::stats::Scalar spills_{stats_, "spills", "count", "spill bursts to off-chip memory"};
  sim::stats::Scalar fills_{stats_, "fills", "count", "fill bursts from off-chip memory"};
  sim::stats::Scalar spilled_entries_{stats_, "spilled_entries", "entry", "entries spilled"};
  sim::stats::Scalar filled_entries_{stats_, "filled_entries", "entry", "entries filled"};
  sim::stats::Scalar offchip_bytes_written_{stats_, "offchip_bytes_written", "byte", "bytes spilled"};
  sim::stats::Scalar offchip_bytes_read_{stats_, "offchip_bytes_read", "byte", "bytes filled"};
  sim::stats::Scalar stall_cycles_{stats_, "stall_cycles", "cycle",
                              "cycles the caller waited for spill and fill bursts"};
  sim::stats::Formula hit_rate_{stats_, "hit_rate", "ratio", "on-chip hits / (hits + misses)",
                                sim::stats::hit_rate_rule()};
  // Only with spill recompute or preorder (the default's statistics stay as they were).
  std::optional<sim::stats::Scalar> dropped_entries_;
};

}  // namespace rbsim::tlm
