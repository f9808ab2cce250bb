// HostDriver: the host side of Fig. 7, a TLM-2.0 initiator that loads a root patch and a
// ray into the HostInterface registers, starts the chip and reads the result, one burst
// per register block (LT: delays annotated on the caller's time). With a patch cache
// (arch.host_interface.patch_cache_entries) the host keeps the cache's tags: a patch held
// in one of a unit's last N entries (LRU) is not written again, its start names the entry.
#pragma once

#include <array>
#include <cstdint>

#include <systemc>
#include <tlm>
#include <deque>
#include <vector>

#include <tlm_utils/simple_initiator_socket.h>

#include "tlm/host_interface.h"
#include "golden/patch.h"
#include "golden/ray.h"

namespace rbsim::tlm {

struct HostResult {
  bool hit = false;
  double t = 0.0, u = 0.0, v = 0.0;
  std::array<std::uint64_t, 5> counters{};  // nodes, leaves, box tests, bisections, cycles
};

// The host software's operations on the chip, as the Controller's thread (which plays the
// host between the chip's root patches, docs/tlm.md) calls them through its port.
class HostDriverIf : public virtual sc_core::sc_interface {
 public:
  // Throws std::invalid_argument when the patch exceeds the register map. `unit` selects
  // the intersection unit's register bank (reg::kBankStride apart).
  virtual void load_patch(const RationalPatch& patch, sc_core::sc_time& delay, int unit) = 0;
  // with_cone: also the CONE registers (the chip's adaptive depth uses the ray's cone),
  // and the start that follows must say so (start's with_cone).
  virtual void load_ray(const Ray& ray, sc_core::sc_time& delay, int unit, bool with_cone) = 0;
  virtual void start(sc_core::sc_time& delay, int unit, bool with_cone) = 0;
  virtual HostResult read_result(sc_core::sc_time& delay, int unit) = 0;
};

class HostDriver : public sc_core::sc_module, public HostDriverIf {
 public:
  explicit HostDriver(sc_core::sc_module_name name);

  tlm_utils::simple_initiator_socket<HostDriver> socket;  // to HostInterface

  void load_patch(const RationalPatch& patch, sc_core::sc_time& delay, int unit = 0) override;
  void load_ray(const Ray& ray, sc_core::sc_time& delay, int unit = 0,
                bool with_cone = false) override;
  void start(sc_core::sc_time& delay, int unit = 0, bool with_cone = false) override;
  std::uint32_t status(sc_core::sc_time& delay, int unit = 0);
  HostResult read_result(sc_core::sc_time& delay, int unit = 0) override;
  // Entries of each unit's patch cache (0: none); before the first load.
  void set_patch_cache(int entries) { cache_entries_ = entries; }
  // Forget every kept patch (a new job: its figures must not depend on earlier jobs).
  void empty_patch_cache() { cache_.clear(); }

 private:
  void access(::tlm::tlm_command command, std::uint64_t address, void* data, std::size_t bytes,
              sc_core::sc_time& delay, int unit);
  // load_patch's register words, reused; one buffer per unit, because in AT a unit's
  // write can wait for the host bus while another unit loads its patch (a deque: growing
  // it keeps the waiting unit's buffer in place).
  std::deque<std::vector<double>> words_;
  struct CachedPatch {
    RationalPatch patch;  // the host's copy: the tag
    int entry = 0;        // where the host interface keeps it
  };
  int cache_entries_ = 0;
  std::vector<std::vector<CachedPatch>> cache_;  // per unit, most recently used first
  std::vector<std::uint32_t> cache_control_;     // per unit: the next start's cache field
  // A load with the cache: true when `p` is kept (nothing to write); sets the start's field.
  bool cached(const RationalPatch& p, int unit);
};

}  // namespace rbsim::tlm
