// IGES entity 128 surfaces (models/scene/iges_reader.h): valid patches or one InputError.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.h"
#include "scene/iges_reader.h"
#include "scene/input_error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = rbsim::fuzz::as_text(data, size);
  try {
    rbsim::fuzz::check_valid(rbsim::parse_iges(text, "fuzz.igs").patches);
  } catch (const rbsim::InputError&) {
  }
  return 0;
}
