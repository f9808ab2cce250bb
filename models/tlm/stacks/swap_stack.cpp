#include "tlm/stacks/swap_stack.h"

#include "sim/unit.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace rbsim::tlm {

namespace {

std::int64_t fixed_max_raw(const ArithFormat& f) {
  return (std::int64_t{1} << (f.int_bits + f.frac_bits)) - 1;
}

}  // namespace

int EntryNumbers::bytes_of(const ArithFormat& format) {
  switch (format.format) {
    case NumberFormat::fp64: return 8;
    case NumberFormat::fp32: return 4;
    case NumberFormat::fixed:
      validate(format);
      // The sign bit plus int_bits + frac_bits magnitude bits, whole bytes.
      return (format.int_bits + format.frac_bits + 1 + 7) / 8;
  }
  throw std::invalid_argument("stack entry: unknown number format");
}

double EntryNumbers::round(double x, Rounding mode) const {
  switch (format.format) {
    case NumberFormat::fp64: return x;
    case NumberFormat::fp32: {
      const float f = static_cast<float>(x);
      if (mode == Rounding::down && static_cast<double>(f) > x)
        return static_cast<double>(std::nextafter(f, -HUGE_VALF));
      return static_cast<double>(f);
    }
    case NumberFormat::fixed: {
      if (std::isnan(x)) return 0.0;
      const double scaled = std::ldexp(x, format.frac_bits);  // exact
      const double r = mode == Rounding::down ? std::floor(scaled) : std::nearbyint(scaled);
      const double max = static_cast<double>(fixed_max_raw(format));
      // + 0.0: fixed point has no -0 (a raw 0 decodes as +0).
      return std::ldexp(std::clamp(r, -max, max), -format.frac_bits) + 0.0;
    }
  }
  return x;
}

std::uint8_t* EntryNumbers::encode(double x, std::uint8_t* out, Rounding mode) const {
  const double v = round(x, mode);
  switch (format.format) {
    case NumberFormat::fp64: std::memcpy(out, &v, 8); return out + 8;
    case NumberFormat::fp32: {
      const float f = static_cast<float>(v);  // exact: v is a float
      std::memcpy(out, &f, 4);
      return out + 4;
    }
    case NumberFormat::fixed: {
      const auto raw = static_cast<std::uint64_t>(
          static_cast<std::int64_t>(std::ldexp(v, format.frac_bits)));
      const int n = bytes();
      for (int b = 0; b < n; ++b) out[b] = static_cast<std::uint8_t>(raw >> (8 * b));
      return out + n;
    }
  }
  return out;
}

double EntryNumbers::decode(const std::uint8_t* in) const {
  switch (format.format) {
    case NumberFormat::fp64: {
      double v;
      std::memcpy(&v, in, 8);
      return v;
    }
    case NumberFormat::fp32: {
      float f;
      std::memcpy(&f, in, 4);
      return static_cast<double>(f);
    }
    case NumberFormat::fixed: {
      const int n = bytes();
      std::uint64_t raw = 0;
      for (int b = 0; b < n; ++b) raw |= static_cast<std::uint64_t>(in[b]) << (8 * b);
      if (n < 8 && (raw >> (8 * n - 1)) & 1u) raw |= ~std::uint64_t{0} << (8 * n);  // sign
      return std::ldexp(static_cast<double>(static_cast<std::int64_t>(raw)), -format.frac_bits);
    }
  }
  return 0.0;
}

SwapStack::SwapStack(sc_core::sc_module_name name, const StackParams& params,
                     sc_core::sc_time clock_period, const char* role)
    : sc_core::sc_module(name),
      memory("memory"),
      params_(params),
      clock_period_(clock_period),
      stats_(this->name(), role) {
  if (params_.spill != CpSpill::store)
    dropped_entries_.emplace(stats_, "dropped_entries", "entry",
                             "entries pushed out without a burst (rebuilt when read)");
}

StackTraffic SwapStack::traffic() const {
  return {spills_.value(), fills_.value(), offchip_bytes_read_.value(),
          offchip_bytes_written_.value(), stall_cycles_.value()};
}

void SwapStack::set_entry_bytes(std::size_t bytes) {
  if (depth() != 0)
    throw std::logic_error(std::string(name()) + ": entry size changed on a non-empty stack");
  if (bytes == 0) throw std::logic_error(std::string(name()) + ": zero entry size");
  entry_bytes_ = bytes;
}

void SwapStack::reset() {
  onchip_count_ = 0;  // the buffer keeps its bytes: they are rewritten before they are read
  offchip_count_ = 0;
}

void SwapStack::push(const std::uint8_t* entry, sc_core::sc_time& delay) {
  std::memcpy(push_slot(delay), entry, entry_bytes_);
}

std::uint8_t* SwapStack::push_slot(sc_core::sc_time& delay) {
  if (entry_bytes_ == 0) throw std::logic_error(std::string(name()) + ": entry size not set");
  if (params_.spill == CpSpill::preorder) {
    // No storage: the entry is dropped as it is pushed (its bytes go nowhere).
    if (dropped_slot_.size() < entry_bytes_) dropped_slot_.resize(entry_bytes_);
    ++offchip_count_;
    ++pushes_;
    ++*dropped_entries_;
    max_depth_.sample_max(static_cast<std::int64_t>(depth()));
    return dropped_slot_.data();
  }
  if (onchip_count_ >= static_cast<std::size_t>(params_.high_watermark)) spill(delay);
  std::uint8_t* slot = push_onchip();
  ++pushes_;
  max_depth_.sample_max(static_cast<std::int64_t>(depth()));
  return slot;
}

std::uint8_t* SwapStack::push_onchip() {
  const std::size_t at = onchip_count_ * entry_bytes_;
  if (onchip_.size() < at + entry_bytes_) onchip_.resize(at + entry_bytes_);
  if (ready_.size() <= onchip_count_) ready_.resize(onchip_count_ + 1);
  ready_[onchip_count_] = sc_core::SC_ZERO_TIME;
  ++onchip_count_;
  max_onchip_depth_.sample_max(static_cast<std::int64_t>(onchip_count_));
  return onchip_.data() + at;
}

void SwapStack::access_top(const char* what, sc_core::sc_time& delay) {
  if (depth() == 0)
    throw std::logic_error(std::string(name()) + ": " + what + " of an empty stack");
  if (top_dropped())
    throw std::logic_error(std::string(name()) + ": " + what +
                           " of a dropped entry (the caller rebuilds it first)");
  if (onchip_count_ == 0) {
    ++misses_;
    fill(std::min<std::size_t>(static_cast<std::size_t>(params_.block_entries), offchip_count_),
         delay, false);
  } else {
    ++onchip_hits_;
    // The top entry may belong to a prefetch block still on its way (sc_time is unsigned:
    // a block that has landed already costs nothing, not a wrapped difference).
    const sc_core::sc_time now = sc_core::sc_time_stamp();
    const sc_core::sc_time ready = ready_[onchip_count_ - 1];
    if (ready > now) stall_until(ready - now, delay);
  }
}

void SwapStack::top(std::uint8_t* entry, sc_core::sc_time& delay) {
  std::memcpy(entry, top_entry(delay), entry_bytes_);
}

const std::uint8_t* SwapStack::top_entry(sc_core::sc_time& delay) {
  access_top("top", delay);
  return onchip_.data() + (onchip_count_ - 1) * entry_bytes_;
}

void SwapStack::pop(sc_core::sc_time& delay) {
  if (onchip_count_ == 0 && offchip_count_ > 0 &&
      (params_.empty_pop == EmptyPop::drop || params_.spill != CpSpill::store)) {
    // The entry is not read: no burst (arch empty_pop: drop; a dropped entry has none).
    --offchip_count_;
    ++pops_;
    return;
  }
  if (onchip_count_ == 0) {
    access_top("pop", delay);  // on demand: the top-most block is read back first
  } else {
    // A pop moves the stack pointer and reads nothing (the path stack's caller reads the
    // top first), so it does not wait for a prefetched entry still on its way: the block's
    // late bytes for a freed slot are dropped. (Until issue 22 item 4 it waited, and a
    // stack draining at the end of a ray waited for each prefetch in full: prefetching
    // gained nothing on NIST FTC-06 at depth 16, stalls equal to the port's busy cycles.)
    ++onchip_hits_;
  }
  --onchip_count_;
  ++pops_;
  if (onchip_count_ < static_cast<std::size_t>(params_.low_watermark) && offchip_count_ > 0) {
    const std::size_t room = static_cast<std::size_t>(params_.onchip_entries) - onchip_count_;
    fill(std::min({static_cast<std::size_t>(params_.block_entries), offchip_count_, room}), delay,
         true);
  }
}

std::size_t SwapStack::rebuild_room() const {
  if (params_.spill == CpSpill::preorder) return 0;
  return std::min({static_cast<std::size_t>(params_.block_entries), offchip_count_,
                   static_cast<std::size_t>(params_.onchip_entries) - onchip_count_});
}

std::uint8_t* SwapStack::rebuilt_slot() {
  if (params_.spill == CpSpill::store || offchip_count_ == 0 ||
      onchip_count_ >= static_cast<std::size_t>(params_.onchip_entries))
    throw std::logic_error(std::string(name()) + ": no dropped entry to take back");
  --offchip_count_;
  return push_onchip();
}

void SwapStack::spill(sc_core::sc_time& delay) {
  const std::size_t n =
      std::min(static_cast<std::size_t>(params_.block_entries), onchip_count_);
  if (params_.spill == CpSpill::store) {
    burst_.assign(onchip_.begin(), onchip_.begin() + static_cast<std::ptrdiff_t>(n * entry_bytes_));
    const sc_core::sc_time done = transfer(::tlm::TLM_WRITE_COMMAND, offchip_count_ * entry_bytes_,
                                           burst_.data(), burst_.size(), delay);
    // Background: the caller waits only when the push needs a slot the block frees (no room
    // between the high watermark and the capacity).
    if (params_.high_watermark >= params_.onchip_entries) stall_until(done, delay);
    ++spills_;
    spilled_entries_ += static_cast<std::int64_t>(n);
    offchip_bytes_written_ += static_cast<std::int64_t>(burst_.size());
  } else {
    // Path-only spill: the block leaves the chip as nothing (its paths are the caller's).
    *dropped_entries_ += static_cast<std::int64_t>(n);
  }
  std::memmove(onchip_.data(), onchip_.data() + n * entry_bytes_,
               (onchip_count_ - n) * entry_bytes_);
  std::copy(ready_.begin() + static_cast<std::ptrdiff_t>(n),
            ready_.begin() + static_cast<std::ptrdiff_t>(onchip_count_), ready_.begin());
  onchip_count_ -= n;
  offchip_count_ += n;
}

void SwapStack::fill(std::size_t n, sc_core::sc_time& delay, bool prefetch) {
  burst_.resize(n * entry_bytes_);
  offchip_count_ -= n;
  const sc_core::sc_time done = transfer(::tlm::TLM_READ_COMMAND, offchip_count_ * entry_bytes_,
                                         burst_.data(), burst_.size(), delay);
  // A prefetch runs in the background: the block lands below the on-chip entries at
  // `arrival` while the caller goes on. A demand fill is waited for.
  sc_core::sc_time arrival = sc_core::SC_ZERO_TIME;
  if (prefetch) {
    arrival = sc_core::sc_time_stamp() + done;
  } else {
    stall_until(done, delay);
  }
  // The block holds the n entries just below the on-chip ones, oldest first.
  if (onchip_.size() < (onchip_count_ + n) * entry_bytes_)
    onchip_.resize((onchip_count_ + n) * entry_bytes_);
  std::memmove(onchip_.data() + burst_.size(), onchip_.data(), onchip_count_ * entry_bytes_);
  std::memcpy(onchip_.data(), burst_.data(), burst_.size());
  if (ready_.size() < onchip_count_ + n) ready_.resize(onchip_count_ + n);
  std::copy_backward(ready_.begin(), ready_.begin() + static_cast<std::ptrdiff_t>(onchip_count_),
                     ready_.begin() + static_cast<std::ptrdiff_t>(onchip_count_ + n));
  std::fill(ready_.begin(), ready_.begin() + static_cast<std::ptrdiff_t>(n), arrival);
  onchip_count_ += n;
  ++fills_;
  filled_entries_ += static_cast<std::int64_t>(n);
  offchip_bytes_read_ += static_cast<std::int64_t>(burst_.size());
  max_onchip_depth_.sample_max(static_cast<std::int64_t>(onchip_count_));
}

sc_core::sc_time SwapStack::transfer(::tlm::tlm_command command, std::uint64_t offset,
                                     std::uint8_t* data, std::size_t bytes,
                                     sc_core::sc_time delay) {
  sim::PooledPayload trans;
  sim::init_payload(*trans, command, static_cast<std::uint64_t>(params_.offchip_base) + offset, data,
               bytes);
  memory->b_transport(*trans, delay);
  if (trans->is_response_error())
    throw std::runtime_error(std::string(name()) + ": off-chip " +
                             (command == ::tlm::TLM_READ_COMMAND ? "fill" : "spill") + " failed: " +
                             trans->get_response_string());
  return delay;
}

void SwapStack::stall_until(sc_core::sc_time done, sc_core::sc_time& delay) {
  if (done <= delay) return;
  stall_cycles_ += static_cast<std::int64_t>((done - delay) / clock_period_ + 0.5);
  delay = done;
}

}  // namespace rbsim::tlm
