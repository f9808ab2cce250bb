// Sweep files (models/sweep/sweep_file.h, parse_sweep_text): a SweepFile or one InputError.
// sweep_file.cpp is compiled in alone (it needs models/scene, not the SystemC chip the rest
// of models/sweep links). A `run: FILE` names a file relative to fuzz/sweep.yaml: one that
// does not exist is the usual refusal.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.h"
#include "scene/input_error.h"
#include "sweep/sweep_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return rbsim::fuzz::refused_only_by<rbsim::InputError>(data, size, [](const std::string& text) {
    (void)rbsim::sweep::parse_sweep_text(text, "fuzz/sweep.yaml");
  });
}
