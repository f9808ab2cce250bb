// Wavefront OBJ free-form surfaces (OBJ 3.0 spec, "Specifying free-form curves/surfaces"
// and "Mathematics for free-form curves/surfaces") as root patches for the chip.
//
// Read: `v x y z [w]` (w: weight, default 1, used only under `cstype rat ...`),
// `cstype [rat] bezier|bspline`, `deg du dv`, `surf s0 s1 t0 t1 v1 v2 ...` (v may be
// `v/vt/vn`; only v is used; negative = relative to the vertices read so far), its body
// `parm u ...`, `parm v ...`, `end`, and `\` line continuations.
//
// Index order: the spec lists a surface's control points "in the order i = 0 to K1 for
// j = 0, followed by i = 0 to K1 for j = 1, and so on until j = K2" — u (i) varies fastest,
// i.e. row by row along u; RationalPatch stores i * count_v + j, so the reader transposes.
//
// B-spline: `parm` is the knot vector (count = points + order). Bézier: `parm` lists the
// global breakpoints of the segments (points = (values - 1)·deg + 1 per direction, spec
// "Bezier"); it becomes a clamped knot vector with interior breakpoints of multiplicity deg.
// No `parm` on a Bézier surface means one segment on [0, 1].
// The surf range s0..s1, t0..t1 must equal the knot domain: evaluating a sub-range would
// need trimming the patch, which the chip's root patch format does not express.
//
// Trimming: `vp u v [w]` parameter vertices, `curv2 vp...` curves in a surface's (u, v)
// domain (the cstype and `deg du` in force; body `parm u` knots), and in a surf body
// `trim u0 u1 curv2d ...` (the outer loop) and `hole u0 u1 curv2d ...` (an inner loop),
// each a closed loop of curve segments: the patch's Trim (trim.h), tested by the host
// after the chip answers. Ignored with one warning each at the end: special curves and
// points (scrv, sp) and the other statements a surface file carries (vt, vn, f, l, p,
// curv, g, o, s, mg, usemtl, mtllib, ctech, stech, ...). An unknown statement is an error (a typo never
// silently drops a surface). Other basis types (bmatrix, cardinal, taylor) are errors.
// Errors: InputError "FILE:LINE: problem" (line of the offending statement's token).
#pragma once

#include <string>
#include <vector>

#include "golden/patch.h"
#include "scene/trim.h"

namespace rbsim {

struct ObjSurfaces {
  std::vector<RationalPatch> patches;  // one per `surf`, in file order
  std::vector<int> lines;              // 1-based line of each patch's `surf`
  std::vector<Trim> trims;             // empty, or one per patch (trim.h)
  // One line each, without the "rbsim: warning: " prefix ("file: ignored 2 trim curves").
  std::vector<std::string> warnings;
};

// Parses OBJ text; `source_name` names it in errors and warnings. Throws InputError,
// also when the text holds no free-form surface.
ObjSurfaces parse_obj(const std::string& text, const std::string& source_name);
ObjSurfaces load_obj(const std::string& path);

}  // namespace rbsim
