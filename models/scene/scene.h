// Scene files (YAML). Top level: `shapes:` (a list, required) and optional settings maps
// named after a settings group (`intersect: {max_depth: 10, hit: any}`). Each shape is a
// single-key map:
//   sphere:   {center: [x,y,z], radius: r}
//   cylinder: {base: [x,y,z], axis: [x,y,z], radius: r, height: h}   (side surface)
//   cone:     {base: [x,y,z], axis: [x,y,z], radius: r, height: h}   (apex at base+h·axis)
//   torus:    {center: [x,y,z], axis: [x,y,z], major_radius: R, minor_radius: r}
//   bilinear: {p00: [..], p10: [..], p01: [..], p11: [..]}
//   teapot: {}   teacup: {}   teaspoon: {}
//   patch:    {order: [k, l], knots_u: [...], knots_v: [...],
//              points: [[[x,y,z,w], ...], ...]}   points[i][j]: i along u, j along v
//   obj:      {file: path.obj}   Wavefront free-form surfaces (obj_reader.h)
//   iges:     {file: path.igs}   IGES entity 128 surfaces with 124 transforms (iges_reader.h);
//             a file with B-rep or trimmed surfaces (143, 144, 186, 510, 514) is read as
//             a B-rep through OpenCASCADE when rbsim has it (cad_reader.h); `reader:
//             surfaces` forces the entity-128 reader, `reader: brep` OpenCASCADE
//   step:     {file: path.stp}   STEP B-rep: one trimmed NURBS patch per face (cad_reader.h)
//             (paths relative to the scene file's folder)
// and any shape may carry `material: NAME` (a material of the run config; `rbsim run`) and
// `transform: {translate: [..], scale: s | [sx,sy,sz],
// rotate: {axis: [..], degrees: a}}` (scale, then rotate, then translate).
// Every key is checked: unknown, duplicate, missing or mistyped keys and invalid geometry
// throw InputError "FILE:LINE: problem" (line of the offending node or shape).
#pragma once

#include <string>

#include "scene/query.h"
#include "scene/settings.h"

namespace YAML {
class Node;
}

namespace rbsim {

// Parses scene text; `source_name` names it in errors. Settings maps are applied to
// *settings (checked and discarded when settings is null).
Scene parse_scene(const std::string& text, const std::string& source_name,
                  Settings* settings = nullptr);
// Reads and parses a scene file; errors name `path`.
Scene load_scene(const std::string& path, Settings* settings = nullptr);

// Pieces of the scene parser for documents that embed a scene (run configs): a `shapes:`
// list appended to `scene`, and one settings group map (`camera: {...}`) applied to
// `settings`. Errors are InputError "SOURCE:LINE: problem".
void read_scene_shapes(const YAML::Node& shapes, const std::string& source_name, Scene& scene);
void read_settings_group(const std::string& group, const YAML::Node& map,
                         const std::string& source_name, Settings& settings);

}  // namespace rbsim
