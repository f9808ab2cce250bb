// Scene YAML (models/scene/scene.h): every input is a scene or one InputError.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.h"
#include "scene/input_error.h"
#include "scene/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = rbsim::fuzz::as_text(data, size);
  try {
    rbsim::Settings settings;
    (void)rbsim::parse_scene(text, "fuzz.yaml", &settings);
  } catch (const rbsim::InputError&) {
  }
  return 0;
}
