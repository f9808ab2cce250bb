// Technology files (models/config/tech_params.h, parse_tech): valid TechParams or one
// TechError (an ArchError).
#include <cstddef>
#include <cstdint>
#include <string>

#include "config/tech_params.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return rbsim::fuzz::refused_only_by<rbsim::tlm::ArchError>(data, size, [](const std::string& text) {
    (void)rbsim::tlm::parse_tech(text, "fuzz.yaml");
  });
}
