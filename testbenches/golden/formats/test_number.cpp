// Bit-accurate fixed point and counted fp32 events (number.h).
#include <cfloat>
#include <cmath>

#include <gtest/gtest.h>

#include "golden/number.h"
#include "scene/settings.h"

namespace rbsim {
namespace {

ArithFormat fixed_format(int int_bits, int frac_bits) {
  return ArithFormat{NumberFormat::fixed, int_bits, frac_bits, FactorRemedy::none};
}

TEST(Fixed, RoundsToNearestEven) {
  ArithScope scope(fixed_format(4, 2));  // lsb 0.25
  EXPECT_EQ(Fixed(0.125).raw, 0);   // tie 0.5 lsb -> even 0
  EXPECT_EQ(Fixed(0.375).raw, 2);   // tie 1.5 lsb -> even 2
  EXPECT_EQ(Fixed(-0.375).raw, -2);
  EXPECT_EQ(Fixed(0.3).raw, 1);
  // Products: 0.75 * 0.25 = 0.1875 = 0.75 lsb -> 1; 0.5 * 0.25 = 0.5 lsb -> 0 (even).
  EXPECT_EQ((Fixed(0.75) * Fixed(0.25)).raw, 1);
  EXPECT_EQ((Fixed(0.5) * Fixed(0.25)).raw, 0);
  EXPECT_EQ((Fixed(1.5) * Fixed(0.25)).raw, 2);  // 1.5 lsb -> 2
  EXPECT_EQ((Fixed(-1.5) * Fixed(0.25)).raw, -2);
  // Quotients: 1 / 3 = 1.33 lsb -> 1; 0.25 / 2 = 0.5 lsb -> 0; 0.75 / 2 = 1.5 lsb -> 2.
  EXPECT_EQ((Fixed(1.0) / Fixed(3.0)).raw, 1);
  EXPECT_EQ((Fixed(0.25) / Fixed(2.0)).raw, 0);
  EXPECT_EQ((Fixed(0.75) / Fixed(2.0)).raw, 2);
  EXPECT_EQ((Fixed(-0.75) / Fixed(2.0)).raw, -2);
}

TEST(Fixed, SaturatesAndCountsEvents) {
  ArithScope scope(fixed_format(3, 4));  // max 2^3 - 2^-4
  const ArithEvents before = arith_events();
  const Fixed big(7.0);
  EXPECT_EQ((big + big).to_double(), 8.0 - 1.0 / 16);
  EXPECT_EQ((Fixed(-7.0) - big).to_double(), -(8.0 - 1.0 / 16));
  EXPECT_EQ((big * big).to_double(), 8.0 - 1.0 / 16);
  EXPECT_EQ(Fixed(100.0).to_double(), 8.0 - 1.0 / 16);
  EXPECT_EQ(arith_events().overflows - before.overflows, 4);
  // Underflow: a non-zero product that rounds to zero.
  const Fixed small = Fixed::from_raw(1);
  EXPECT_EQ((small * small).raw, 0);
  EXPECT_EQ(arith_events().underflows - before.underflows, 1);
  // Division by zero saturates with the dividend's sign and counts as invalid.
  EXPECT_EQ((Fixed(1.0) / Fixed(0.0)).to_double(), 8.0 - 1.0 / 16);
  EXPECT_EQ(arith_events().invalid - before.invalid, 1);
}

TEST(Fixed, ScopeNestsAndValidates) {
  {
    ArithScope a(fixed_format(4, 8));
    EXPECT_EQ(Fixed::lsb(), 1.0 / 256);
    {
      ArithScope b(fixed_format(2, 2));
      EXPECT_EQ(Fixed::lsb(), 0.25);
    }
    EXPECT_EQ(Fixed::lsb(), 1.0 / 256);
  }
  EXPECT_THROW(ArithScope(fixed_format(20, 40)), std::invalid_argument);
  EXPECT_THROW(ArithScope(fixed_format(0, 40)), std::invalid_argument);
}

TEST(F32, CountsOverflowAndUnderflow) {
  const ArithEvents before = arith_events();
  const F32 big(1e38), tiny(1e-30);
  EXPECT_TRUE(std::isinf((big * big).v));
  EXPECT_EQ(arith_events().overflows - before.overflows, 1);
  EXPECT_EQ((tiny * tiny).v, 0.0f);
  EXPECT_EQ(arith_events().underflows - before.underflows, 1);
  // Rounding is IEEE single: 1 + 2^-24 rounds to 1 (tie to even).
  EXPECT_EQ((F32(1.0) + F32(std::ldexp(1.0, -24))).v, 1.0f);
  EXPECT_EQ((F32(1.0) + F32(std::ldexp(1.0, -24))).to_double(), 1.0);
}

TEST(Rounding, OutwardOntoTheGrid) {
  ArithFormat f32;
  f32.format = NumberFormat::fp32;
  const double x = 0.1;  // not a float
  EXPECT_LT(round_down(f32, x), x);
  EXPECT_GT(round_up(f32, x), x);
  EXPECT_EQ(static_cast<double>(static_cast<float>(round_up(f32, x))), round_up(f32, x));
  const ArithFormat fx = fixed_format(4, 3);
  EXPECT_EQ(round_down(fx, 0.3), 0.25);
  EXPECT_EQ(round_up(fx, 0.3), 0.375);
  EXPECT_EQ(round_up(fx, 100.0), 16.0 - 0.125);  // saturated
  ArithFormat f64;
  EXPECT_EQ(round_down(f64, x), x);
}

TEST(Prescale, FitsTheSceneWithMargin) {
  const ArithFormat f = fixed_format(12, 40);
  const double lo[3] = {-3.0, 10.0, 0.0}, hi[3] = {5.0, 11.0, 100.0};
  const ScenePrescale p = choose_prescale(f, lo, hi);
  EXPECT_EQ(p.centre[0], 1.0);
  EXPECT_EQ(p.centre[2], 50.0);
  // Half extent 50 -> scaled <= 2^9 = 512 and > 256 (the largest power of two that fits).
  EXPECT_LE(50.0 * p.scale, 512.0);
  EXPECT_GT(50.0 * p.scale, 256.0);
  EXPECT_EQ(std::ilogb(p.scale), std::ilogb(p.scale * 1.5));  // a power of two
}

// The arith.* keys set the options the golden kernels and the SystemC units read.
TEST(ArithKeys, MapToSubdivisionOptions) {
  Settings s;
  const SettingRegistry& r = settings_registry();
  r.set(s, "arith.format", "fixed");
  r.set(s, "arith.int_bits", "10");
  r.set(s, "arith.frac_bits", "30");
  r.set(s, "arith.remedy", "unit_knots");
  const ArithFormat& a = s.intersect.subdivision.arith;
  EXPECT_EQ(a.format, NumberFormat::fixed);
  EXPECT_EQ(a.int_bits, 10);
  EXPECT_EQ(a.frac_bits, 30);
  EXPECT_EQ(a.remedy, FactorRemedy::unit_knots);
  EXPECT_THROW(r.set(s, "arith.format", "fp16"), SettingError);
  EXPECT_THROW(r.set(s, "arith.frac_bits", "0"), SettingError);
}

// One name table per enum serves to_string, the arith.* parser and the YAML writer: every
// name parses to its value and is written back as that name.
TEST(ArithKeys, NameTablesServeBothDirections) {
  const SettingRegistry& r = settings_registry();
  const Setting* format_key = r.find("arith.format");
  const Setting* remedy_key = r.find("arith.remedy");
  ASSERT_NE(format_key, nullptr);
  ASSERT_NE(remedy_key, nullptr);
  EXPECT_EQ(format_key->domain, "fp64|fp32|fixed");
  EXPECT_EQ(remedy_key->domain, "none|stage_division|unit_knots|both");
  Settings s;
  for (const auto& n : kNumberFormatNames) {
    r.set(s, "arith.format", n.name);
    EXPECT_EQ(s.intersect.subdivision.arith.format, n.value);
    EXPECT_STREQ(to_string(n.value), n.name);
    EXPECT_EQ(format_key->format(s), n.name);
  }
  for (const auto& n : kFactorRemedyNames) {
    r.set(s, "arith.remedy", n.name);
    EXPECT_EQ(s.intersect.subdivision.arith.remedy, n.value);
    EXPECT_STREQ(to_string(n.value), n.name);
    EXPECT_EQ(remedy_key->format(s), n.name);
  }
  EXPECT_EQ(value_of(kNumberFormatNames, "fp32"), NumberFormat::fp32);
  EXPECT_FALSE(value_of(kNumberFormatNames, "fp16").has_value());
  EXPECT_STREQ(to_string(static_cast<NumberFormat>(7)), "?");
}

}  // namespace
}  // namespace rbsim
