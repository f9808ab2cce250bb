// Number formats of the datapath: the kernels of the bisecting, box and ray-box
// units are written once over a number type T (Embree style) and run in
//   fp64   double, the reference (bit-identical to the untemplated kernels),
//   fp32   IEEE single with round-to-nearest-even, overflow/underflow events counted,
//   fixed  two's complement with int_bits integer and frac_bits fraction bits, products
//          and quotients rounded to nearest even, results saturated (events counted).
// Storage between units (RationalPatch, Box) stays double: every fp32 value and every
// fixed value with int_bits + frac_bits <= 52 is exactly a double, so a value stored and
// loaded again is unchanged and the formats need no second patch type.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "golden/enum_names.h"

namespace rbsim {

enum class NumberFormat { fp64, fp32, fixed };

// Remedies for the range of the Fig. 6 factors f (docs/numerics.md).
enum class FactorRemedy {
  none,            // the paper: f is a product of knot differences (in root parameters)
  stage_division,  // postponed division performed when control points are pushed (Fig. 4)
  unit_knots,      // each subpatch's knots mapped to [0, 1] for the arithmetic
  both             // unit_knots and stage_division (postponed division in fp32/fixed)
};
inline bool uses_unit_knots(FactorRemedy r) {
  return r == FactorRemedy::unit_knots || r == FactorRemedy::both;
}
inline bool uses_stage_division(FactorRemedy r) {
  return r == FactorRemedy::stage_division || r == FactorRemedy::both;
}

struct ArithFormat {
  NumberFormat format = NumberFormat::fp64;
  // Fixed point: value = raw · 2^-frac_bits, |raw| <= 2^(int_bits + frac_bits) - 1.
  int int_bits = 12;
  int frac_bits = 40;
  FactorRemedy remedy = FactorRemedy::none;
};

inline constexpr EnumName<NumberFormat> kNumberFormatNames[] = {
    {"fp64", NumberFormat::fp64}, {"fp32", NumberFormat::fp32}, {"fixed", NumberFormat::fixed}};
inline constexpr EnumName<FactorRemedy> kFactorRemedyNames[] = {
    {"none", FactorRemedy::none},
    {"stage_division", FactorRemedy::stage_division},
    {"unit_knots", FactorRemedy::unit_knots},
    {"both", FactorRemedy::both}};
inline const char* to_string(NumberFormat format) { return name_of(kNumberFormatNames, format); }
inline const char* to_string(FactorRemedy remedy) { return name_of(kFactorRemedyNames, remedy); }

// Checks int_bits >= 1, frac_bits >= 1, int_bits + frac_bits <= 52 (exact in a double);
// throws std::invalid_argument naming the field.
void validate(const ArithFormat& format);

// Unit roundoff of the format relative to a value of magnitude `magnitude`: 2^-24 ·
// magnitude for fp32, 2^-53 · magnitude for fp64, half an lsb for fixed (absolute).
double unit_roundoff(const ArithFormat& format, double magnitude);

// Range events of the current thread (SystemC threads are coroutines on one OS thread and
// a kernel call never yields, so per-thread counts are per call when read around it).
struct ArithEvents {
  std::int64_t overflows = 0;   // fp32: a finite operation gave ±inf; fixed: saturated
  std::int64_t underflows = 0;  // a non-zero exact result became 0 (or fp32 subnormal)
  std::int64_t invalid = 0;     // division by zero or NaN
  std::int64_t total() const { return overflows + underflows + invalid; }
};
// Inline and constant-initialised: a direct thread-local access, no call (every unit
// operation of the TLM model reads it twice).
inline thread_local ArithEvents t_arith_events;
inline ArithEvents& arith_events() { return t_arith_events; }

// "fp64", "fp32" or "fixed I.F" (e.g. "fixed 12.40"): the format as messages name it.
std::string format_label(const ArithFormat& format);

// The warning a run prints once on stderr when its datapath left the format
// (docs/numerics.md, safe pairs): "N arithmetic overflows in fixed 12.40; <advice>", or,
// without overflows but with a remedy lacking unit knots, "N arithmetic underflows in ...;
// <advice>" (underflows and invalid operations: the Fig. 6 factors vanished); "" when
// neither. The advice names the remedy that keeps the factors in range, or, with it
// already on, more integer bits or fp64.
std::string overflow_warning(const ArithFormat& format, const ArithEvents& events);

// The arithmetic below is inline: the stress suite's fp32 and fixed-point runs spend most
// of their time in it (perf: out-of-line calls and ldexp were over half of a fixed run).

// fp32 with event counting.
struct F32 {
  float v = 0.0f;
  F32() = default;
  explicit F32(double x) : v(static_cast<float>(x)) { check_load(x); }
  static F32 raw(float x) {
    F32 r;
    r.v = x;
    return r;
  }
  double to_double() const { return static_cast<double>(v); }

  friend F32 operator+(F32 a, F32 b) { return checked(a.v + b.v, a.v, b.v, false); }
  friend F32 operator-(F32 a, F32 b) { return checked(a.v - b.v, a.v, b.v, false); }
  friend F32 operator*(F32 a, F32 b) { return checked(a.v * b.v, a.v, b.v, true); }
  friend F32 operator/(F32 a, F32 b) {
    if (b.v == 0.0f) ++arith_events().invalid;
    return checked(a.v / b.v, a.v, b.v, true);
  }
  friend bool operator<(F32 a, F32 b) { return a.v < b.v; }

 private:
  void check_load(double x) const {
    if (std::isfinite(x) && !std::isfinite(v)) ++arith_events().overflows;
    if (x != 0.0 && std::fabs(v) < std::numeric_limits<float>::min()) ++arith_events().underflows;
  }
  // `product`: a zero result from non-zero operands is an underflow (sums may cancel).
  // The common case (a finite normal result) is one compare.
  static F32 checked(float r, float a, float b, bool product) {
    if (std::fabs(r) >= std::numeric_limits<float>::min() &&
        std::fabs(r) <= std::numeric_limits<float>::max()) {
      return raw(r);
    }
    return checked_rare(r, a, b, product);
  }
  static F32 checked_rare(float r, float a, float b, bool product);
};

// The fixed-point format of the current thread (set by ArithScope), with its powers of two:
// x · 2^F and raw · 2^-F as products by a power of two: exact like ldexp (scaling up cannot
// underflow and overflows to ±inf as ldexp does; |raw| · 2^-F is a normal double), so the
// same bits at a fraction of ldexp's cost.
struct FixedState {
  int frac_bits = 40;
  std::int64_t max_raw = (std::int64_t{1} << 52) - 1;
  double scale = 0x1p+40;      // 2^frac_bits
  double inv_scale = 0x1p-40;  // 2^-frac_bits
};
inline thread_local FixedState t_fixed_state;

// 64x64-bit products and 2^F-scaled dividends need 128 bits (GCC/Clang extension).
__extension__ typedef __int128 FixedWide;

// Fixed point; the format of the current thread is set by ArithScope.
struct Fixed {
  std::int64_t raw = 0;
  Fixed() = default;
  explicit Fixed(double x) {
    const FixedState& s = t_fixed_state;
    if (std::isnan(x)) {
      ++arith_events().invalid;
      return;
    }
    // x · 2^F is exact; rounded to nearest even as nearbyint in the default rounding mode.
    const double scaled = round_to_integer(x * s.scale);
    if (!(std::fabs(scaled) <= static_cast<double>(s.max_raw))) {
      ++arith_events().overflows;
      raw = scaled > 0 ? s.max_raw : -s.max_raw;
      return;
    }
    raw = static_cast<std::int64_t>(scaled);
    if (raw == 0 && x != 0.0) ++arith_events().underflows;
  }
  static Fixed from_raw(std::int64_t r) {
    Fixed f;
    f.raw = r;
    return f;
  }
  double to_double() const { return static_cast<double>(raw) * t_fixed_state.inv_scale; }

  friend Fixed operator+(Fixed a, Fixed b) { return from_raw(saturate(a.raw + b.raw)); }
  friend Fixed operator-(Fixed a, Fixed b) { return from_raw(saturate(a.raw - b.raw)); }
  friend Fixed operator*(Fixed a, Fixed b) {
    const FixedWide p = static_cast<FixedWide>(a.raw) * b.raw;
    const FixedWide r = shift_rne(p, t_fixed_state.frac_bits);
    if (r == 0 && p != 0) ++arith_events().underflows;
    return from_raw(saturate(r));
  }
  friend Fixed operator/(Fixed a, Fixed b);
  friend bool operator<(Fixed a, Fixed b) { return a.raw < b.raw; }

  static std::int64_t saturate(FixedWide r) {
    const std::int64_t max = t_fixed_state.max_raw;
    if (r > max) {
      ++arith_events().overflows;
      return max;
    }
    if (r < -max) {
      ++arith_events().overflows;
      return -max;
    }
    return static_cast<std::int64_t>(r);
  }
  // Largest representable magnitude and the lsb of the current thread's format.
  static double max_value() {
    return static_cast<double>(t_fixed_state.max_raw) * t_fixed_state.inv_scale;
  }
  static double lsb() { return t_fixed_state.inv_scale; }

 private:
  // n / 2^shift (shift >= 0) rounded to nearest, ties to even: the datapath's product
  // rounding (a right shift with guard and sticky bits). On n itself, not its magnitude:
  // the arithmetic shift floors, rem is in [0, 2^shift), and rounding to nearest even is
  // odd-symmetric, so this is the magnitude's rounding negated, without its branches.
  static FixedWide shift_rne(FixedWide n, int shift) {
    if (shift == 0) return n;
    FixedWide q = n >> shift;
    const FixedWide one = 1;
    const FixedWide rem = n & ((one << shift) - 1);  // n - q · 2^shift, two's complement
    const FixedWide half = one << (shift - 1);
    if (rem > half || (rem == half && (q & 1) != 0)) ++q;
    return q;
  }
  // nearbyint(v) in the default rounding mode (to nearest, ties to even) without the
  // library call: adding and removing 2^52 rounds a |v| < 2^52 to an integer; larger
  // values (and ±inf) are integers already. Only the sign of a zero result may differ,
  // which the integer conversion drops.
  static double round_to_integer(double v) {
    constexpr double kTwo52 = 0x1p+52;
    if (!(std::fabs(v) < kTwo52)) return v;
    return v >= 0.0 ? (v + kTwo52) - kTwo52 : (v - kTwo52) + kTwo52;
  }
};

// Sets the fixed-point format of the current thread for the kernels of one unit call and
// restores the previous one (kernels nest: a bisection inside a subdivision).
class ArithScope {
 public:
  explicit ArithScope(const ArithFormat& format);
  ~ArithScope();
  ArithScope(const ArithScope&) = delete;
  ArithScope& operator=(const ArithScope&) = delete;

 private:
  FixedState saved_;
};

// Load/store between the double storage and the format.
template <class T>
inline T load(double x) {
  return T(x);
}
template <>
inline double load<double>(double x) {
  return x;
}
inline double store(double x) { return x; }
inline double store(F32 x) { return x.to_double(); }
inline double store(Fixed x) { return x.to_double(); }

// Calls fn(T{}) with T the format's number type (double, F32 or Fixed) inside an
// ArithScope, so a kernel is written once as a generic lambda or template.
template <class Fn>
decltype(auto) with_number_type(const ArithFormat& format, Fn&& fn) {
  switch (format.format) {
    case NumberFormat::fp32: return fn(F32{});
    case NumberFormat::fixed: {
      ArithScope scope(format);
      return fn(Fixed{});
    }
    case NumberFormat::fp64: break;
  }
  return fn(0.0);
}

// Rounds a double bound outward onto the format's grid: the largest format value <= x
// (down) or the smallest >= x (up). fp64 returns x.
double round_down(const ArithFormat& format, double x);
double round_up(const ArithFormat& format, double x);

// Scene pre-scaling for fixed point (docs/numerics.md): x' = (x - centre) · scale with
// scale a power of two, so the scene box fits in ±2^(int_bits - 3) (margin: box corners
// differences and slab intermediates stay in range), and a ray's direction additionally by
// dir_scale (a power of two making its largest component 0.5..1), so t' = t / dir_scale
// stays below 2^int_bits. Exact powers of two keep the transform free of rounding beyond
// the translation.
struct ScenePrescale {
  double centre[3] = {0.0, 0.0, 0.0};
  double scale = 1.0;
};
// From the bounds lo/hi of the scene (or of one root patch).
ScenePrescale choose_prescale(const ArithFormat& format, const double lo[3], const double hi[3]);

}  // namespace rbsim
