// DirectTarget: a module that implements the TLM-2.0 forward interface itself and binds
// its plain target socket to it, as the SystemC TLM examples' targets do. An initiator's
// b_transport is then one virtual call into the module; tlm_utils::simple_target_socket
// adds a registered-callback hop and a virtual thunk to every call, and an lt frame makes
// one of these calls per unit operation, several per subdivided node.
//
// The units here are blocking (LT: annotated delay; AT: the call waits): nb_transport_fw
// is refused with a command error, there is no DMI and no debug transport.
#pragma once

#include <systemc>
#include <tlm>

namespace rbsim::sim {

class DirectTarget : public ::tlm::tlm_fw_transport_if<> {
 public:
  ::tlm::tlm_sync_enum nb_transport_fw(::tlm::tlm_generic_payload& trans, ::tlm::tlm_phase&,
                                       sc_core::sc_time&) override {
    trans.set_response_status(::tlm::TLM_COMMAND_ERROR_RESPONSE);
    return ::tlm::TLM_COMPLETED;
  }
  bool get_direct_mem_ptr(::tlm::tlm_generic_payload&, ::tlm::tlm_dmi&) override {
    return false;
  }
  unsigned int transport_dbg(::tlm::tlm_generic_payload&) override { return 0; }
};

// The socket a DirectTarget binds to itself.
using DirectTargetSocket = ::tlm::tlm_target_socket<32>;

}  // namespace rbsim::sim
