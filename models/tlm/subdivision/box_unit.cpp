#include "tlm/subdivision/box_unit.h"

#include <new>
#include <type_traits>

namespace rbsim::tlm {

void BoxUnit::configure(const ArithFormat& format, bool polynomial) {
  format_ = format;
  polynomial_ = polynomial;
  arith_.watch(format);
}

std::int64_t BoxUnit::cycles_for(std::int64_t points, bool divides) const {
  if (points <= 0) return 0;
  return row_cycles(points, true, divides) + params_.compare_cycles;
}

std::int64_t BoxUnit::row_cycles(std::int64_t points, bool first_row, bool divides) const {
  if (points <= 0) return 0;
  const std::int64_t interval = divides && !params_.pipelined ? params_.divide_cycles : 1;
  const std::int64_t first = divides ? params_.divide_cycles : 1;
  return first_row ? first + (points - 1) * interval : points * interval;
}

void BoxUnit::b_transport(::tlm::tlm_generic_payload& trans, sc_core::sc_time& delay) {
  BoxRequest& r = sim::request_of<BoxRequest>(trans);
  bool divide = true;  // found in the box's own pass over the points (box_divides)
  arith_.begin();
  // Constructed in place (C++17 elision: box_of writes r.box itself); assigning its result
  // copied the box right after its stores, a store-forwarding stall.
  static_assert(std::is_trivially_destructible_v<Box>, "r.box is overwritten, not destroyed");
  ::new (static_cast<void*>(&r.box)) Box(box_of(*r.patch, format_, polynomial_, &divide));
  arith_.add();
  const auto n = static_cast<std::int64_t>(r.patch->points.size());
  r.cycles = cycles_for(n, divide);
  if (!divide) {
    ++undivided_;
    saved_ += cycles_for(n, true) - r.cycles;
  }
  account(r.cycles, delay);
  points_ += n;
  trans.set_response_status(::tlm::TLM_OK_RESPONSE);
}

}  // namespace rbsim::tlm
