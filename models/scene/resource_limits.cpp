#include "scene/resource_limits.h"

#include <cstdlib>

#include <fmt/format.h>

#include "scene/input_error.h"

namespace rbsim {

const std::vector<LimitInfo>& limit_table() {
  // Defaults: each is far above the project's own inputs and below what would exhaust a
  // 24 GiB machine (a frame pixel is 52 bytes plus its EXR copy; a YAML node ~200 bytes).
  static const std::vector<LimitInfo> table = {
      {LimitId::input_bytes, "input file size", "RBSIM_MAX_INPUT_BYTES", 256ull << 20,
       "bytes read from one input file (scene, run config, arch, rays CSV, OBJ, IGES)"},
      {LimitId::yaml_nodes, "YAML nodes", "RBSIM_MAX_YAML_NODES", 5'000'000,
       "nodes of one YAML file counted with its aliases expanded"},
      {LimitId::patch_points, "control points per patch", "RBSIM_MAX_PATCH_POINTS", 1'000'000,
       "control points of one patch (YAML, OBJ or IGES)"},
      {LimitId::scene_patches, "patches per scene", "RBSIM_MAX_SCENE_PATCHES", 2'000'000,
       "patches of one scene, all shapes together"},
      {LimitId::frame_pixels, "frame pixels", "RBSIM_MAX_FRAME_PIXELS", 4096ull * 4096,
       "camera.width x camera.height of a `rbsim run` frame"},
  };
  return table;
}

std::uint64_t limit(LimitId id) {
  const LimitInfo& info = limit_table()[static_cast<std::size_t>(id)];
  const char* env = std::getenv(info.env);
  if (env == nullptr || *env == '\0') return info.value;
  long long value = 0;
  if (!parse_integer(env, value) || value < 1) {
    throw InputError(info.env, fmt::format("expected a whole number >= 1, got '{}'", env));
  }
  return static_cast<std::uint64_t>(value);
}

std::string limit_problem(LimitId id, const std::string& what, std::uint64_t value) {
  const LimitInfo& info = limit_table()[static_cast<std::size_t>(id)];
  return fmt::format("{} ({}) exceeds the {} limit of {} (raise it with {}=N)", what, value,
                     info.name, limit(id), info.env);
}

std::string limits_markdown() {
  std::string out = "| limit | default | override | meaning |\n|---|---:|---|---|\n";
  for (const LimitInfo& l : limit_table()) {
    out += fmt::format("| {} | {} | `{}=N` | {} |\n", l.name, l.value, l.env, l.meaning);
  }
  return out;
}

}  // namespace rbsim
