// Run configs of `rbsim run`: strict YAML naming the architecture, the
// scene, the camera, lights, materials and every setting. Top-level keys:
//   include: [other.yaml, ...]   loaded first, in order; this file's keys override them
//   arch: baseline | path.yaml   architecture for the chip engine (stored by golden)
//   arch_set: {KEY: VALUE, ...}  architecture overrides (KEY as `--set arch.KEY=VALUE`)
//   scene: path.yaml             a scene file (models/scene), or inline:
//   shapes: [...]                a scene's shape list (shapes may carry `material: NAME`)
//   lights: [- point: {position, color, intensity} | - directional: {direction, ...}]
//   materials: {NAME: {type: lambert|phong, color, ks, shininess, reflectance}, ...}
//   camera: {...} render: {...} intersect: {...} skip: {...}   settings groups (registry)
// Later sources override earlier ones key by key: settings keys and material names one at
// a time; `lights` and the scene (scene or shapes) as a whole. `--set KEY=VALUE` comes
// last. Paths are relative to the file that names them. Errors are InputError
// "FILE:LINE: problem" (unknown keys, bad values, include cycles, undefined materials).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "scene/chip_fit.h"
#include "scene/query.h"
#include "scene/settings.h"

namespace rbsim {

struct Light {
  enum class Kind { point, directional } kind = Kind::point;
  Vec3 position{0.0};                 // point lights
  Vec3 direction{0.0, 0.0, -1.0};     // directional: the direction light travels
  Vec3 color{1.0};
  double intensity = 1.0;             // no distance falloff (Whitted's point sources)
};

struct Material {
  enum class Kind { lambert, phong } kind = Kind::lambert;
  Vec3 color{0.8};           // diffuse (and ambient) reflectance
  double ks = 0.0;           // Phong specular weight (phong only)
  double shininess = 32.0;   // Phong exponent (phong only)
  double reflectance = 0.0;  // mirror weight: adds reflectance x the reflected radiance
};

struct RunConfig {
  std::string name = "default";    // config file stem: the run folder out/<name>/
  std::string source = "<default>";  // the top config file, for messages
  std::string arch = "baseline";
  // Overrides of `arch` as "KEY=VALUE", applied in order: the files' `arch_set` maps, then
  // `--set arch.KEY=VALUE` (the command appends those).
  std::vector<std::string> arch_sets;
  // The resolved architecture as YAML, when the command resolved it: written commented
  // into config.resolved.yaml (for reading; `arch` + `arch_set` are what parse back).
  std::string arch_resolved_yaml;
  Settings settings;
  Scene scene;
  std::string scene_path;          // absolute path of a scene file; empty: inline shapes
  std::string scene_source;        // file holding the shapes (for material errors)
  std::string inline_shapes_yaml;  // inline shapes as YAML (`shapes:` block), for resolved
  std::vector<Light> lights;
  std::map<std::string, Material> materials;  // always holds "default"
  // Material of every patch (index into material_list), from its shape's `material:`.
  std::vector<std::string> material_names;
  std::vector<Material> material_list;
  std::vector<int> patch_material;
  // The scene split to the chip's limits (fit_run_to_chip): what it did; patches_in 0:
  // not split yet.
  FitReport fit;
  ChipLimits limits;
  // No `lights:` given: the renderer adds a headlight (a point light at the camera).
  bool headlight = false;
  // Where a camera key was last set (a file line or "--set camera.…"): camera errors name it.
  std::string camera_where;
};

// Splits the scene's patches to the chip's register limits (chip_fit.h) and rebinds the
// materials to the pieces. Every command that traces a run calls it once, with the
// resolved architecture's limits, before any engine sees the scene (golden included).
void fit_run_to_chip(RunConfig& config, const ChipLimits& limits);

// The compiled-in default run (`rbsim run` with no config): teapot, exact NURBS sphere
// and torus over a bilinear ground patch, one point light, 320x240, baseline arch, lt.
const std::string& default_run_config_text();

// Parses a config; `source` names it in errors and is its include base (a path, or
// "<default>" for the embedded text, which resolves paths against the working folder).
// `sets` are --set KEY=VALUE assignments applied last.
RunConfig parse_run_config(const std::string& text, const std::string& source,
                           const std::vector<std::string>& sets = {});
// parse_run_config in two steps, for a caller that applies many sets to one text (the
// sweep planner): the files alone, then the sets and the checks of the whole (a scene, the
// frame-pixel limit, the camera). parse_run_config(t, s, sets) ==
// with_run_sets(read_run_files(t, s), sets).
RunConfig read_run_files(const std::string& text, const std::string& source);
RunConfig with_run_sets(RunConfig config, const std::vector<std::string>& sets);
RunConfig load_run_config(const std::string& path, const std::vector<std::string>& sets = {});

// The fully resolved config (every key with its value); parse_run_config accepts it back
// and renders the same frame. resolved_inputs_yaml, then the lights and materials.
std::string resolved_config_yaml(const RunConfig& config);

// The part of config.resolved.yaml that every command running a model writes (`rbsim run`
// and sweep points through resolved_config_yaml, `rbsim rays --stats`): `header` as the
// first line (a comment), the architecture (its spec, the arch_set overrides, the resolved
// architecture as comments when not empty), the scene (`scene_yaml`: "scene: PATH\n" or the
// inline shapes) and every setting.
std::string resolved_inputs_yaml(const std::string& header, const std::string& arch,
                                 const std::vector<std::string>& arch_sets,
                                 const std::string& arch_resolved_yaml,
                                 const std::string& scene_yaml, const Settings& settings);

}  // namespace rbsim
