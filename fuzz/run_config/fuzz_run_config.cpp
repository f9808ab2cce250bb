// Run configs (models/host/run_config.h), read as a file in a scratch folder so that
// `include:` and `scene:` resolve there (the corpus's configs name files that do not
// exist: their errors are InputErrors too). The resolved config must parse back.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include <stdlib.h>  // mkdtemp

#include "fuzz_common.h"
#include "scene/input_error.h"
#include "render/run_config.h"

namespace {
// A path in a fresh empty folder: relative includes and scenes resolve to nothing there.
const std::string& config_path() {
  static const std::string path = [] {
    char dir[] = "/tmp/rbsim-fuzz-run-XXXXXX";
    if (mkdtemp(dir) == nullptr) std::abort();
    return std::string(dir) + "/run.yaml";
  }();
  return path;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return rbsim::fuzz::refused_only_by<rbsim::InputError>(data, size, [](const std::string& text) {
    const rbsim::RunConfig config = rbsim::parse_run_config(text, config_path());
    (void)rbsim::parse_run_config(rbsim::resolved_config_yaml(config), config_path());
  });
}
