// Unit: what every computational module of the intersection unit shares (Fig. 7/8): a
// stats group named after the module path with operations, busy cycles and utilization,
// and the LT convention that an operation annotates its latency on the caller's delay.
//
// Unit requests travel in a tlm_generic_payload whose data pointer is the typed request
// (the payload's length is the request's size, checked on arrival), so every unit is
// reached through a socket and AT mode can add phases without rewiring.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>

#include "sim/timing.h"
#include "sim/busy_trace.h"
#include "sim/stats.h"

namespace rbsim::sim {

class Unit : public sc_core::sc_module {
 public:
  Unit(sc_core::sc_module_name name, sc_core::sc_time clock_period);
  const stats::Group& stats() const { return stats_; }
  sc_core::sc_time clock_period() const { return clock_period_; }
  // clock_period() * cycles, from a table for short operations (the same values: the
  // double product and its rounding were a visible share of every unit operation).
  sc_core::sc_time cycles_time(std::int64_t cycles) const {
    if (cycles >= 0 && cycles < kCycleTimes) return cycle_times_[static_cast<std::size_t>(cycles)];
    return clock_period_ * static_cast<double>(cycles);
  }

  // AT: the caller times the operations and reports busy intervals (the SubdivisionUnit's
  // sub-units in either mode: it times them from its schedule); account() only counts.
  void set_timing(TimingMode mode) { mode_ = mode; }
  // Busy intervals go to `trace` while *gate (the owning Controller's "ray is traced").
  void attach_trace(BusyTrace* trace, int pid, const bool* gate);
  // Whether trace_busy records anything now (callers skip computing its times otherwise).
  bool tracing() const { return trace_ && *gate_; }
  // [start, end) absolute, when tracing is on for the current ray.
  void trace_busy(const sc_core::sc_time& start, const sc_core::sc_time& end) {
    if (trace_ && *gate_) trace_->busy(track_, start, end);
  }

 protected:
  // One operation of `cycles` cycles: counted, and added to `delay` (LT). Inline: every
  // unit operation calls it.
  void account(std::int64_t cycles, sc_core::sc_time& delay) {
    ++operations_;
    busy_cycles_ += cycles;
    const sc_core::sc_time start = delay;
    delay += cycles_time(cycles);
    // LT: `delay` is the caller's local time, ahead of sc_time_stamp().
    if (mode_ == TimingMode::lt && trace_)
      trace_busy(sc_core::sc_time_stamp() + start, sc_core::sc_time_stamp() + delay);
  }

  TimingMode mode_ = TimingMode::lt;
  BusyTrace* trace_ = nullptr;
  int track_ = -1;
  const bool* gate_ = nullptr;

  sc_core::sc_time clock_period_;
  static constexpr std::int64_t kCycleTimes = 256;
  std::array<sc_core::sc_time, kCycleTimes> cycle_times_;
  stats::Group stats_;
  stats::Scalar operations_{stats_, "operations", "count", "operations performed"};
  stats::Scalar busy_cycles_{stats_, "busy_cycles", "cycle", "cycles spent operating"};
  stats::Formula utilization_{stats_, "utilization", "ratio", "busy cycles / simulated cycles",
                              stats::utilization_rule()};
};

// A plain LT payload: no byte enables, one streaming burst of `bytes`.
inline void init_payload(::tlm::tlm_generic_payload& trans, ::tlm::tlm_command command,
                         std::uint64_t address, void* data, std::size_t bytes) {
  trans.set_command(command);
  trans.set_address(address);
  trans.set_data_ptr(static_cast<unsigned char*>(data));
  trans.set_data_length(static_cast<unsigned>(bytes));
  trans.set_streaming_width(static_cast<unsigned>(bytes));
  trans.set_byte_enable_ptr(nullptr);
  trans.set_dmi_allowed(false);
  trans.set_response_status(::tlm::TLM_INCOMPLETE_RESPONSE);
}

template <typename Request>
Request& request_of(::tlm::tlm_generic_payload& trans) {
  if (trans.get_data_length() != sizeof(Request) || trans.get_data_ptr() == nullptr)
    throw std::logic_error("unit request of the wrong type");
  return *reinterpret_cast<Request*>(trans.get_data_ptr());
}

// Payloads reused across unit requests: constructing one allocates its extension array,
// a malloc and a free per request otherwise. A free list, not one payload per
// call site, because an AT request can wait inside b_transport while another unit's thread
// (a coroutine on the same OS thread) sends the same kind of request.
class PayloadPool {
 public:
  ::tlm::tlm_generic_payload* acquire() {
    if (free_.empty()) return grow();
    ::tlm::tlm_generic_payload* p = free_.back();
    free_.pop_back();
    return p;
  }
  void release(::tlm::tlm_generic_payload* p) { free_.push_back(p); }
  // A namespace-scope object, not a function-local static: no guard test per transaction.
  static PayloadPool& instance() { return pool_; }

 private:
  ::tlm::tlm_generic_payload* grow();  // a new payload (out of line: the rare path)
  static PayloadPool pool_;
  std::vector<std::unique_ptr<::tlm::tlm_generic_payload>> owned_;
  std::vector<::tlm::tlm_generic_payload*> free_;
};

// A payload from the pool for the scope of one transaction (initiators whose transactions
// can overlap: the HostDriver serves every unit, a SwapStack's bursts; unit requests use
// UnitSocket's own payload).
class PooledPayload {
 public:
  PooledPayload() : p_(PayloadPool::instance().acquire()) {}
  ~PooledPayload() { PayloadPool::instance().release(p_); }
  PooledPayload(const PooledPayload&) = delete;
  PooledPayload& operator=(const PooledPayload&) = delete;
  ::tlm::tlm_generic_payload& operator*() const { return *p_; }
  ::tlm::tlm_generic_payload* operator->() const { return p_; }

 private:
  ::tlm::tlm_generic_payload* p_;
};

// The initiator socket of a unit request: it owns the one payload its requests travel in.
// A socket's requests never overlap (its owner waits for each, LT or AT: a unit request
// starts nothing that sends on the same socket), so the payload's constant fields are set
// once and a request writes only its data pointer and length (a pooled payload per request
// initialised every field: ~14 requests per lt node). transport() holds the payload for
// the request (UnitSocket::Held) and so checks the no-overlap rule.
template <typename Owner>
class UnitSocket : public tlm_utils::simple_initiator_socket<Owner> {
 public:
  explicit UnitSocket(const char* name) : tlm_utils::simple_initiator_socket<Owner>(name) {
    init_payload(payload_, ::tlm::TLM_WRITE_COMMAND, 0, nullptr, 0);
  }
  // The payload for one request, held until the returned guard goes (also when the target
  // throws); std::logic_error while another request holds it.
  class Held {
   public:
    explicit Held(UnitSocket& s) : s_(s) {
      if (s_.in_flight_)
        throw std::logic_error(std::string(s_.name()) + ": overlapping unit requests");
      s_.in_flight_ = true;
    }
    ~Held() { s_.in_flight_ = false; }
    Held(const Held&) = delete;
    Held& operator=(const Held&) = delete;
    ::tlm::tlm_generic_payload& operator*() const { return s_.payload_; }

   private:
    UnitSocket& s_;
  };

 private:
  ::tlm::tlm_generic_payload payload_;
  bool in_flight_ = false;
};

// Sends `request` through `socket` (LT: b_transport, delay annotated).
template <typename Owner, typename Request>
void transport(UnitSocket<Owner>& socket, Request& request, sc_core::sc_time& delay) {
  const typename UnitSocket<Owner>::Held held(socket);
  ::tlm::tlm_generic_payload& trans = *held;
  trans.set_data_ptr(reinterpret_cast<unsigned char*>(&request));
  trans.set_data_length(sizeof(Request));
  trans.set_streaming_width(sizeof(Request));
  trans.set_response_status(::tlm::TLM_INCOMPLETE_RESPONSE);
  socket->b_transport(trans, delay);
  if (trans.is_response_error())
    throw std::runtime_error(std::string(socket.name()) + ": " + trans.get_response_string());
}

}  // namespace rbsim::sim
