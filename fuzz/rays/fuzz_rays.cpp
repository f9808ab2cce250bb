// Ray CSV files (models/scene/rays_csv.h): rays with finite, non-zero directions or one
// InputError.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "fuzz_common.h"
#include "scene/input_error.h"
#include "scene/rays_csv.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return rbsim::fuzz::refused_only_by<rbsim::InputError>(data, size, [](const std::string& text) {
    for (const rbsim::Ray& r : rbsim::parse_rays_csv(text, "fuzz.csv")) {
      for (int a = 0; a < 3; ++a) {
        if (!std::isfinite(r.origin[a]) || !std::isfinite(r.direction[a])) std::abort();
      }
      if (r.direction == rbsim::Vec3(0.0)) std::abort();
    }
  });
}
