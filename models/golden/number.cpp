// Number formats of the datapath: event counting, fixed-point rounding and saturation.
#include "golden/number.h"

#include <algorithm>
#include <cfloat>
#include <cstring>
#include <stdexcept>

namespace rbsim {

namespace {

using i128 = FixedWide;
__extension__ typedef unsigned __int128 u128;

// |n| / |d| rounded to nearest, ties to even, for 0 <= n < 2^127 and 0 < d < 2^63. When
// the quotient fits in 64 bits (the high word of n below d: every quotient that does not
// saturate), one 128-by-64-bit divide instruction instead of the library's 128-bit
// division (perf: __divmodti4 was 6 % of a fixed-point run); the same quotient and
// remainder either way.
void divide_magnitudes(u128 n, std::uint64_t d, u128& q,
                       std::uint64_t& rem) {
#if defined(__x86_64__)
  const std::uint64_t hi = static_cast<std::uint64_t>(n >> 64);
  if (hi < d) {
    std::uint64_t lo = static_cast<std::uint64_t>(n);
    std::uint64_t r = hi;
    __asm__("divq %[d]" : "+a"(lo), "+d"(r) : [d] "r"(d) : "cc");
    q = lo;
    rem = r;
    return;
  }
#endif
  q = n / d;
  rem = static_cast<std::uint64_t>(n - q * d);
}

// n / d rounded to nearest, ties to even (d != 0, |d| < 2^63).
i128 divide_rne(i128 n, i128 d) {
  const bool negative = (n < 0) != (d < 0);
  const auto mn = static_cast<u128>(n < 0 ? -n : n);
  const auto md = static_cast<std::uint64_t>(d < 0 ? -d : d);
  u128 q = 0;
  std::uint64_t rem = 0;
  divide_magnitudes(mn, md, q, rem);
  const u128 rem2 = static_cast<u128>(rem) * 2;
  if (rem2 > md || (rem2 == md && (q & 1) != 0)) ++q;
  const auto sq = static_cast<i128>(q);
  return negative ? -sq : sq;
}

// 2^e, built from its bits for a normal exponent: ldexp's value at a
// fraction of its cost (every fixed-point kernel call sets its scope; perf).
double pow2(int e) {
  if (e < -1022 || e > 1023) return std::ldexp(1.0, e);  // (formats not yet validated)
  const std::uint64_t bits = static_cast<std::uint64_t>(1023 + e) << 52;
  double x;
  std::memcpy(&x, &bits, sizeof x);
  return x;
}

// The lsb and largest magnitude of a fixed-point format (Fixed::lsb, Fixed::max_value).
double fixed_lsb(const ArithFormat& format) { return pow2(-format.frac_bits); }
double fixed_max(const ArithFormat& format) {
  return static_cast<double>((std::int64_t{1} << (format.int_bits + format.frac_bits)) - 1) *
         fixed_lsb(format);
}

}  // namespace

void validate(const ArithFormat& format) {
  if (format.int_bits < 1) {
    throw std::invalid_argument("arith.int_bits: " + std::to_string(format.int_bits) +
                                ", expected >= 1");
  }
  if (format.frac_bits < 1) {
    throw std::invalid_argument("arith.frac_bits: " + std::to_string(format.frac_bits) +
                                ", expected >= 1");
  }
  // Storage is double: a fixed value must be exactly representable (53-bit significand).
  if (format.int_bits + format.frac_bits > 52) {
    throw std::invalid_argument("arith.int_bits + arith.frac_bits: " +
                                std::to_string(format.int_bits + format.frac_bits) +
                                ", expected <= 52");
  }
}

std::string format_label(const ArithFormat& format) {
  if (format.format != NumberFormat::fixed) return to_string(format.format);
  return "fixed " + std::to_string(format.int_bits) + "." + std::to_string(format.frac_bits);
}

std::string overflow_warning(const ArithFormat& format, const ArithEvents& events) {
  const bool unit = uses_unit_knots(format.remedy);
  const std::int64_t vanished = events.underflows + events.invalid;
  if (events.overflows <= 0 && (unit || vanished <= 0)) return "";
  const std::string remedy = to_string(format.remedy);
  std::string advice;
  if (!unit) {
    advice = "arith.remedy=" + remedy +
             " lets the Fig. 6 factors leave the format, so hits may be wrong: use "
             "arith.remedy=unit_knots (docs/numerics.md)";
  } else if (format.format == NumberFormat::fixed) {
    advice = "values beyond " + std::to_string(format.int_bits) +
             " integer bits even with arith.remedy=" + remedy +
             ", so hits may be wrong: raise arith.int_bits or use arith.format=fp64 "
             "(docs/numerics.md)";
  } else {
    advice = "values beyond the format's range even with arith.remedy=" + remedy +
             ", so hits may be wrong: use arith.format=fp64 (docs/numerics.md)";
  }
  const bool over = events.overflows > 0;
  return std::to_string(over ? events.overflows : vanished) + " arithmetic " +
         (over ? "overflows" : "underflows") + " in " + format_label(format) + "; " + advice;
}

double unit_roundoff(const ArithFormat& format, double magnitude) {
  switch (format.format) {
    // A product by a power of two is rounded once, as ldexp rounds: the same bits.
    case NumberFormat::fp32: return magnitude * 0x1p-24;
    case NumberFormat::fixed: return pow2(-format.frac_bits - 1);
    case NumberFormat::fp64: break;
  }
  return magnitude * 0x1p-53;
}


F32 F32::checked_rare(float r, float a, float b, bool product) {
  ArithEvents& e = arith_events();
  if (!std::isfinite(r)) {
    if (std::isnan(r)) {
      ++e.invalid;
    } else if (std::isfinite(a) && std::isfinite(b)) {
      ++e.overflows;
    }
  } else if (r != 0.0f ? std::fabs(r) < FLT_MIN : (product && a != 0.0f && b != 0.0f)) {
    ++e.underflows;
  }
  return raw(r);
}

Fixed operator/(Fixed a, Fixed b) {
  if (b.raw == 0) {
    ++arith_events().invalid;
    const std::int64_t max = t_fixed_state.max_raw;
    return Fixed::from_raw(a.raw == 0 ? 0 : (a.raw > 0 ? max : -max));
  }
  const i128 n = static_cast<i128>(a.raw) * (i128{1} << t_fixed_state.frac_bits);
  const i128 r = divide_rne(n, b.raw);
  if (r == 0 && a.raw != 0) ++arith_events().underflows;
  return Fixed::from_raw(Fixed::saturate(r));
}

ArithScope::ArithScope(const ArithFormat& format) : saved_(t_fixed_state) {
  validate(format);
  FixedState& s = t_fixed_state;
  s.frac_bits = format.frac_bits;
  s.max_raw = (std::int64_t{1} << (format.int_bits + format.frac_bits)) - 1;
  s.scale = pow2(format.frac_bits);
  s.inv_scale = pow2(-format.frac_bits);
}

ArithScope::~ArithScope() { t_fixed_state = saved_; }

double round_down(const ArithFormat& format, double x) {
  switch (format.format) {
    case NumberFormat::fp32: {
      const float f = static_cast<float>(x);
      return static_cast<double>(static_cast<double>(f) <= x ? f : std::nextafter(f, -HUGE_VALF));
    }
    case NumberFormat::fixed: {
      validate(format);  // as the scope this used to open
      const double lsb = fixed_lsb(format);
      return std::max(std::floor(x / lsb) * lsb, -fixed_max(format));
    }
    case NumberFormat::fp64: break;
  }
  return x;
}

double round_up(const ArithFormat& format, double x) {
  switch (format.format) {
    case NumberFormat::fp32: {
      const float f = static_cast<float>(x);
      return static_cast<double>(static_cast<double>(f) >= x ? f : std::nextafter(f, HUGE_VALF));
    }
    case NumberFormat::fixed: {
      validate(format);  // as the scope this used to open
      const double lsb = fixed_lsb(format);
      return std::min(std::ceil(x / lsb) * lsb, fixed_max(format));
    }
    case NumberFormat::fp64: break;
  }
  return x;
}

ScenePrescale choose_prescale(const ArithFormat& format, const double lo[3], const double hi[3]) {
  ScenePrescale p;
  double half = 0.0;
  for (int a = 0; a < 3; ++a) {
    p.centre[a] = 0.5 * (lo[a] + hi[a]);
    half = std::max(half, 0.5 * (hi[a] - lo[a]));
  }
  if (!(half > 0.0) || !std::isfinite(half)) return p;
  // Largest power of two with half · scale <= 2^(int_bits - 3).
  const int e = format.int_bits - 3 - (std::ilogb(half) + 1);
  p.scale = std::ldexp(1.0, e);
  return p;
}

}  // namespace rbsim
