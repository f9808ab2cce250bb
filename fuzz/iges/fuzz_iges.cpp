// IGES entity 128 surfaces (models/scene/iges_reader.h): valid patches or one InputError.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.h"
#include "scene/iges_reader.h"
#include "scene/input_error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return rbsim::fuzz::refused_only_by<rbsim::InputError>(data, size, [](const std::string& text) {
    rbsim::fuzz::check_valid(rbsim::parse_iges(text, "fuzz.igs").patches);
  });
}
