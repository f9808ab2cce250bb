// Architecture YAML (models/config/arch_params.h): a valid ArchParams or one ArchError.
#include <cstddef>
#include <cstdint>
#include <string>

#include "config/arch_params.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return rbsim::fuzz::refused_only_by<rbsim::tlm::ArchError>(data, size, [](const std::string& text) {
    (void)rbsim::tlm::parse_arch_params(text, "fuzz.yaml");
  });
}
