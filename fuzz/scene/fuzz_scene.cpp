// Scene YAML (models/scene/scene.h): every input is a scene or one InputError.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.h"
#include "scene/input_error.h"
#include "scene/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return rbsim::fuzz::refused_only_by<rbsim::InputError>(data, size, [](const std::string& text) {
    rbsim::Settings settings;
    (void)rbsim::parse_scene(text, "fuzz.yaml", &settings);
  });
}
