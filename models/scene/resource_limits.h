// Resource limits: what one input may make rbsim allocate. Every reader checks its limit
// before it allocates, and refuses with InputError "FILE:LINE: ... exceeds the limit" (the
// table of docs/usage/limits.md, which a test compares with limits_markdown()). Each limit is
// overridable by its environment variable, e.g. RBSIM_MAX_SCENE_PATCHES=5000000.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace rbsim {

enum class LimitId {
  input_bytes,    // bytes read from one input file (scene, run config, arch, rays, OBJ, IGES)
  yaml_nodes,     // nodes of one YAML document with its aliases expanded
  patch_points,   // control points of one patch
  scene_patches,  // patches of one scene
  frame_pixels,   // camera.width x camera.height
};

struct LimitInfo {
  LimitId id;
  const char* name;     // short name used in messages
  const char* env;      // environment variable that overrides it
  std::uint64_t value;  // built-in default
  const char* meaning;
};

// Every limit, in LimitId order.
const std::vector<LimitInfo>& limit_table();

// The limit in force: the environment's override or the default. A malformed override
// throws InputError naming the variable.
std::uint64_t limit(LimitId id);

// "WHAT (VALUE) exceeds the NAME limit of N (raise it with ENV=N)", for an error message.
std::string limit_problem(LimitId id, const std::string& what, std::uint64_t value);

// docs/usage/limits.md's table (Markdown): limit, default, environment variable, meaning.
std::string limits_markdown();

}  // namespace rbsim
