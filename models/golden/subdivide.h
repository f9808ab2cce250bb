// Subdivision kernels of the bisecting units (paper §4, Figs. 5, 6 and 8).
//
// A curve is refined from its old knot vector tau to a new one t ⊇ tau by the Oslo
// algorithm: classic (Fig. 5, one division per affine step) or modified (Fig. 6,
// division-free inner loop, one final division d_j = R_mu / f_mu, which may be postponed
// by carrying f into the next subdivision). A bisection inserts the parameter midpoint up
// to full multiplicity (= order), so both halves are independent B-splines.
#pragma once

#include <array>
#include <cmath>
#include <vector>

#include "golden/number.h"
#include "golden/patch.h"

namespace rbsim {

enum class OsloVariant { classic, modified };

struct SubdivisionOptions {
  OsloVariant oslo = OsloVariant::modified;
  // Fig. 6 note: do not perform d_j = R_mu / f_mu; carry f_mu into the next subdivision
  // (stored in RationalPatch::factors). Only meaningful with OsloVariant::modified.
  // The run's default (intersect.postpone_division); the datapath schedule's own default
  // (DatapathParams, Table 1) and a bare RunShape (area model) are the postponed design.
  bool postpone_division = false;
  // skip.bezier: Bézier patches (one span, clamped, no carried factors) take the midpoint
  // de Casteljau path: adds and halvings only. Off means every patch goes through the Oslo
  // path. Either half of bisect_u/bisect_v takes it too, so the chip's bisecting units
  // compute the golden model's points bit for bit.
  bool skip_bezier = true;
  // skip.polynomial: a patch whose weights are all equal (takes_polynomial_path) skips the
  // w lane: x, y, z are the 4-lane path's bit for bit; w is the exact constant instead of
  // the w lane's rounded R_w / f (docs/numerics.md states the resulting tolerance).
  bool skip_polynomial = true;
  // Number format of the bisecting units and the factor remedy (number.h, arith.* keys).
  // fp64 with remedy none is the reference; the Fig. 6 exponent rescaling below is part of
  // fp64 only (an fp32 or fixed datapath has no such adjustment: docs/numerics.md).
  ArithFormat arith;
};

// Operation counts of one kernel call, for statistics and the datapath schedule.
struct SubdivisionWork {
  long new_points = 0;     // control points produced by a triangle (not copied)
  long copied_points = 0;  // control points whose knot window was unchanged (copied)
  long multiplies = 0;
  long adds = 0;           // additions and subtractions
  long divides = 0;
  long halvings = 0;  // de Casteljau midpoints: exact scalings by 1/2 (exponent decrement)
  // Modified Oslo only: exact power-of-two rescalings of a (R_i, f_i) pair that keep f_i
  // inside the double range (R_i/f_i is unchanged bit for bit; see subdivide.cpp).
  long rescales = 0;
  // Which kernel path the call took (skip.bezier, skip.polynomial), so a caller timing it
  // need not test the patch again (each test loops over the patch: perf).
  // subpatches_of and subpatch_of report their input patch's path (the first bisection's:
  // the halves inherit it), the unit every bisection of the step is counted under.
  bool bezier_path = false;
  bool polynomial_path = false;
  // Range of |f| over every factor a Fig. 6 triangle produced (docs/numerics.md), when
  // track_factors is set: log2 of the smallest non-zero and of the largest |f|, and the
  // zero factors (underflowed to 0).
  bool track_factors = false;
  double f_log2_min = HUGE_VAL;
  double f_log2_max = -HUGE_VAL;
  long f_zero = 0;
};

// Refines one curve: P (count = tau.size() - order points, stride `stride` in `points`)
// with factors f (empty = ones) to new knots t. Writes t.size() - order points to `out`
// (and factors to `out_f` when postponing; otherwise out_f is cleared).
void oslo_refine(int order, const std::vector<double>& tau, const HPoint* points,
                 const double* factors, int stride, const std::vector<double>& t,
                 const SubdivisionOptions& options, std::vector<HPoint>& out,
                 std::vector<double>& out_f, SubdivisionWork* work = nullptr);

// The refined knot vector of a bisection: `knots` with the domain midpoint inserted up to
// multiplicity `order`. `split_index` receives the number of control points of the low
// half.
std::vector<double> bisection_knots(const std::vector<double>& knots, int order, int count,
                                    int* split_index);
// The same into a caller-owned buffer (no allocation once `out` has the capacity).
void bisection_knots_into(const std::vector<double>& knots, int order, int count,
                          std::vector<double>& out, int* split_index);

enum class Half { low = 0, high = 1 };

// One bisecting unit: splits `in` at the midpoint of its u (resp. v) domain and writes the
// requested half to `out` (whose buffers are reused). Both halves are computed by the same
// operations whichever is requested, so a half restored later is bit-identical.
void bisect_u(const RationalPatch& in, Half half, RationalPatch& out,
              const SubdivisionOptions& options, SubdivisionWork* work = nullptr);
void bisect_v(const RationalPatch& in, Half half, RationalPatch& out,
              const SubdivisionOptions& options, SubdivisionWork* work = nullptr);

// Quadrant digit of a subpatch: 2 * u_half + v_half (0 = low u, low v; 3 = high u, high v).
using Quad = std::array<RationalPatch, 4>;

// The subdivision unit (Fig. 8): one bisection in u, then one in v of each half.
void subpatches_of(const RationalPatch& patch, Quad& out, const SubdivisionOptions& options,
                   SubdivisionWork* work = nullptr);
// One quadrant only (two bisections), identical to subpatches_of(...)[digit].
void subpatch_of(const RationalPatch& patch, int digit, RationalPatch& out,
                 RationalPatch& scratch, const SubdivisionOptions& options,
                 SubdivisionWork* work = nullptr);

// Stage-boundary remedy (FactorRemedy::stage_division): the postponed division R / f of
// every control point, performed in options.arith's format; `out` has no factors. A patch
// without factors is copied.
void divide_factors(const RationalPatch& in, RationalPatch& out,
                    const SubdivisionOptions& options, SubdivisionWork* work = nullptr);

// True when a bisection of `patch` under `options` takes the Bézier fast path (midpoint de
// Casteljau) resp. the 3-lane polynomial path. Polynomial means every weight is one value c
// and no factors are carried, or (a carried-factor patch of the 3-lane path itself) every
// w equals its factor, i.e. R_w = f exactly with c = 1. Postponing the division needs
// c == 1 (R_w = c·f would not be exact), so other constant weights take it unpostponed
// only. The property is inherited: both halves of a polynomial patch are polynomial.
bool takes_bezier_path(const RationalPatch& patch, const SubdivisionOptions& options);
bool takes_polynomial_path(const RationalPatch& patch, const SubdivisionOptions& options);

// The kernel path of a bisection (takes_bezier_path, takes_polynomial_path), when the
// caller knows it: the quadrant step of a Bézier patch decides once for all three
// bisections, as subpatches_of does (a half inherits both properties).
struct KernelPath {
  bool bezier = false;
  bool polynomial = false;
};

// One bisecting unit computing both halves (either may be null) in one pass: the Bézier
// path's single triangle per curve, or the Oslo triangles of each half; bit-identical to
// bisect_u/bisect_v of each half. `known` (optional) skips the path tests: a Bézier
// quadrant step's v bisections take the u bisection's path.
void bisect_halves(const RationalPatch& in, bool along_u, RationalPatch* low,
                   RationalPatch* high, const SubdivisionOptions& options,
                   SubdivisionWork* work = nullptr,
                   const KernelPath* known = nullptr);

// Midpoint de Casteljau split of a Bézier patch (is_bezier(), no factors) into quadrants.
void bezier_subpatches_of(const RationalPatch& patch, Quad& out,
                          SubdivisionWork* work = nullptr);

}  // namespace rbsim
