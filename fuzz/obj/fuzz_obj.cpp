// Wavefront OBJ free-form surfaces (models/scene/obj_reader.h): valid patches or one
// InputError.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.h"
#include "scene/input_error.h"
#include "scene/obj_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return rbsim::fuzz::refused_only_by<rbsim::InputError>(data, size, [](const std::string& text) {
    rbsim::fuzz::check_valid(rbsim::parse_obj(text, "fuzz.obj").patches);
  });
}
