// Ray files (CSV) in and per-ray results (CSV) out, for `rbsim rays`.
//
// Input: header exactly `ox,oy,oz,dx,dy,dz` (blanks around names allowed), one ray per
// row, finite numbers, non-zero direction (need not be unit length; t is in units of |d|).
// A header-only file is valid. Errors are InputError "FILE:LINE: problem", the header
// being line 1.
//
// Output: one row per input ray, same order, header kRaysOutputHeader: the hit's columns,
// then the counters marked kInCsv in RBSIM_RAY_COUNTERS (intersect.h). Doubles are written
// with %.17g (round-trip). A miss is written as hit=0, t=-1, patch=-1 and 0 in u, v, point
// and normal (never empty or nan, so every column parses as a number); its counters are
// still written.
#pragma once

#include <string>
#include <vector>

#include "golden/intersect.h"
#include "scene/query.h"
#include "golden/ray.h"

namespace rbsim {

inline constexpr const char* kRaysInputHeader = "ox,oy,oz,dx,dy,dz";
// The first columns; an existing file starting with them is an rbsim output that `rays`
// may replace (anything else is the user's and is refused without --force).
inline constexpr const char* kRaysOutputPrefix = "hit,t,u,v,patch";
extern const char* const kRaysOutputHeader;  // built before main (no static-init use)

std::vector<Ray> parse_rays_csv(const std::string& text, const std::string& source_name);
std::vector<Ray> load_rays_csv(const std::string& path);

// Appends one output row (with its newline) for a ray's result and counters.
void append_ray_row(std::string& out, const SceneHit& hit, const RayCounters& counters);

}  // namespace rbsim
