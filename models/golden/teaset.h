// The Newell tea set (teapot, teacup, teaspoon) as bicubic Bézier patches. The data is
// data/teaset/ (MIT, see data/teaset/LICENSE and PROVENANCE.md), embedded at build time.
#pragma once

#include <string>
#include <vector>

#include "golden/patch.h"

namespace rbsim {

// Parses the classic teaset layout: patch count N, N lines of 16 one-based vertex indices
// (row-major 4x4 net), vertex count M, M lines "x,y,z". Throws GeometryError naming
// `source_name`, the line and the problem. Index 4·r + c of a patch line is control point
// (i = r along u, j = c along v); each patch is a bicubic Bézier patch with weights 1.
std::vector<RationalPatch> parse_teaset(const std::string& text,
                                        const std::string& source_name);

// teapot() reverses v of every patch so that du x dv points outward (the data faces in);
// the teacup and teaspoon data already face outward and are returned as parsed.
std::vector<RationalPatch> teapot();
std::vector<RationalPatch> teacup();
std::vector<RationalPatch> teaspoon();

}  // namespace rbsim
