// Stack entries in the datapath's number format: bytes per number per format,
// the encodings (fp32 binary32, fixed raw two's complement, little-endian), lossless for
// kernel values and rounded for the root, entry sizes of both stacks, and whole-chip runs
// in every format (each in a forked child: SystemC elaborates once per process) whose hits
// equal the golden model's, whose off-chip traffic shrinks with the entry size, and whose
// stage divisions are timed on bisect_u.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "chip_fixtures.h"
#include "tlm/stacks/control_point_stack.h"
#include "tlm/stacks/path_stack.h"
#include "golden/shapes.h"
#include "golden/subdivide.h"
#include "golden/teaset.h"

namespace rbsim::tlm {
namespace {

using testing::grid_rays;
using testing::same_bits;
using testing::source_dir;

ArithFormat format_of(NumberFormat f, int int_bits = 12, int frac_bits = 40) {
  return ArithFormat{f, int_bits, frac_bits, FactorRemedy::none};
}

TEST(EntryNumbers, BytesFollowTheFormat) {
  EXPECT_EQ(EntryNumbers::bytes_of(format_of(NumberFormat::fp64)), 8);
  EXPECT_EQ(EntryNumbers::bytes_of(format_of(NumberFormat::fp32)), 4);
  // ceil((int_bits + frac_bits + 1) / 8): sign + magnitude bits.
  EXPECT_EQ(EntryNumbers::bytes_of(format_of(NumberFormat::fixed, 12, 40)), 7);  // 53 bits
  EXPECT_EQ(EntryNumbers::bytes_of(format_of(NumberFormat::fixed, 8, 23)), 4);   // 32 bits
  EXPECT_EQ(EntryNumbers::bytes_of(format_of(NumberFormat::fixed, 8, 24)), 5);   // 33 bits
  EXPECT_EQ(EntryNumbers::bytes_of(format_of(NumberFormat::fixed, 3, 4)), 1);    // 8 bits
  EXPECT_THROW(EntryNumbers::bytes_of(format_of(NumberFormat::fixed, 30, 30)),
               std::invalid_argument);
  EXPECT_THROW(EntryNumbers::bytes_of(format_of(NumberFormat::fixed, 0, 30)),
               std::invalid_argument);
}

TEST(EntryNumbers, Fp32IsABinary32RoundedToNearest) {
  const EntryNumbers n{format_of(NumberFormat::fp32)};
  std::uint8_t b[4];
  n.encode(0.1, b);
  const float f = 0.1f;
  EXPECT_EQ(std::memcmp(b, &f, 4), 0);
  EXPECT_TRUE(same_bits(n.decode(b), static_cast<double>(0.1f)));
  // A float value is lossless; rounding down gives the float below.
  n.encode(1.5, b);
  EXPECT_EQ(n.decode(b), 1.5);
  EXPECT_LT(n.round(0.1, EntryNumbers::Rounding::down), 0.1);
  EXPECT_EQ(n.round(0.1, EntryNumbers::Rounding::down),
            static_cast<double>(std::nextafter(0.1f, 0.0f)));
  n.encode(-0.0, b);
  EXPECT_TRUE(std::signbit(n.decode(b)));
}

TEST(EntryNumbers, FixedIsRawTwosComplementLittleEndianSaturated) {
  const ArithFormat fx = format_of(NumberFormat::fixed, 3, 4);  // 1 byte, lsb 1/16, max 127/16
  const EntryNumbers n{fx};
  std::uint8_t b[8] = {0};
  n.encode(-1.5, b);  // raw -24
  EXPECT_EQ(b[0], 0xE8);
  EXPECT_EQ(n.decode(b), -1.5);
  n.encode(100.0, b);  // saturates to 127
  EXPECT_EQ(b[0], 0x7F);
  EXPECT_EQ(n.decode(b), 127.0 / 16.0);
  n.encode(-100.0, b);  // -127, not -128 (|raw| <= 2^(i+f) - 1)
  EXPECT_EQ(n.decode(b), -127.0 / 16.0);
  EXPECT_EQ(n.round(0.09375), 0.125);  // 1.5 lsb: ties to even (2)
  EXPECT_EQ(n.round(0.03125), 0.0);    // 0.5 lsb: ties to even (0)
  EXPECT_EQ(n.round(0.1, EntryNumbers::Rounding::down), 0.0625);
  EXPECT_FALSE(std::signbit(n.round(-0.01)));  // no -0 in fixed point
  // Seven bytes of the default format, sign-extended on decode.
  const EntryNumbers w{format_of(NumberFormat::fixed, 12, 40)};
  const double v = -std::ldexp(3.0, -40) - 1000.0;
  std::uint8_t b7[8] = {0};
  EXPECT_EQ(w.encode(v, b7) - b7, 7);
  EXPECT_EQ(b7[7], 0);  // not written
  EXPECT_TRUE(same_bits(w.decode(b7), v));
}

RationalPatch bicubic_net() {
  RationalPatch p;
  p.order_u = p.order_v = p.count_u = p.count_v = 4;
  return p;
}

TEST(EntrySizes, ControlPointEntriesPerFormat) {
  const RationalPatch b = bicubic_net();
  // 10 header + 16 knots x 8 bytes (binary64 in every format) + 64 coordinates (+ 16
  // factors) in the format's bytes.
  EXPECT_EQ(cp_entry_bytes(b, false, format_of(NumberFormat::fp64)), 10u + 16u * 8u + 64u * 8u);
  EXPECT_EQ(cp_entry_bytes(b, false, format_of(NumberFormat::fp32)), 10u + 16u * 8u + 64u * 4u);
  EXPECT_EQ(cp_entry_bytes(b, true, format_of(NumberFormat::fp32)), 10u + 16u * 8u + 80u * 4u);
  EXPECT_EQ(cp_entry_bytes(b, true, format_of(NumberFormat::fixed, 12, 40)),
            10u + 16u * 8u + 80u * 7u);
  EXPECT_EQ(cp_entry_bytes(b, false, format_of(NumberFormat::fixed, 8, 23)),
            10u + 16u * 8u + 64u * 4u);
}

TEST(EntrySizes, PathEntriesPerFormat) {
  // 1 digit byte (path_length 4) + 3 bytes + t_near in the format.
  EXPECT_EQ(path_entry_bytes(4, 12, format_of(NumberFormat::fp64)), 12u);
  EXPECT_EQ(path_entry_bytes(4, 12, format_of(NumberFormat::fp32)), 8u);
  EXPECT_EQ(path_entry_bytes(4, 12, format_of(NumberFormat::fixed, 12, 40)), 11u);
  EXPECT_THROW(path_entry_bytes(4, 12, format_of(NumberFormat::fixed, 40, 40)),
               std::invalid_argument);
  // t_near is held rounded down: a lower bound for the pops and pruning.
  const ArithFormat f32 = format_of(NumberFormat::fp32);
  std::vector<std::uint8_t> bytes(path_entry_bytes(4, 12, f32));
  const PathEntry e{0x9Bu, 4, 7, 0, 0.1, false};
  encode_path_entry(e, 4, f32, bytes.data());
  const PathEntry back = decode_path_entry(bytes.data(), 4, f32);
  EXPECT_TRUE(back == path_entry_value(e, f32));
  EXPECT_LE(back.t_near, 0.1);
  EXPECT_EQ(back.t_near, static_cast<double>(std::nextafter(0.1f, 0.0f)));
  EXPECT_EQ(back.digits, 0x9Bu);
}

// Empty vectors may have null data(), which memcmp must not get even for 0 bytes (UBSan).
bool same_bytes(const void* a, const void* b, std::size_t n) {
  return n == 0 || std::memcmp(a, b, n) == 0;
}

bool same_patch_bits(const RationalPatch& a, const RationalPatch& b) {
  return a.points.size() == b.points.size() && a.factors.size() == b.factors.size() &&
         a.knots_u == b.knots_u && a.knots_v == b.knots_v &&
         same_bytes(a.points.data(), b.points.data(), a.points.size() * sizeof(HPoint)) &&
         same_bytes(a.factors.data(), b.factors.data(), a.factors.size() * sizeof(double));
}

// A subpatch the format's kernels computed is held exactly; the root (doubles such as the
// sphere's sqrt(2)/2 weights) comes back rounded, as cp_entry_value says, knots unchanged.
void expect_kernel_values_lossless(const ArithFormat& format) {
  RationalPatch root = make_sphere(Vec3(0.3, -0.2, 0.1), 1.1)[0];
  SubdivisionOptions o;
  o.arith = format;
  o.postpone_division = true;
  RationalPatch low, high, q[2];
  bisect_halves(root, true, &low, &high, o, nullptr);
  bisect_halves(high, false, &q[0], &q[1], o, nullptr);
  const std::size_t size = cp_entry_bytes(root, true, format);
  std::vector<std::uint8_t> bytes;
  RationalPatch back;
  ASSERT_FALSE(q[1].factors.empty());
  encode_cp_entry(q[1], 2, true, format, size, bytes);
  EXPECT_EQ(decode_cp_entry(bytes.data(), true, format, back), 2);
  EXPECT_TRUE(same_patch_bits(back, q[1]));
  EXPECT_TRUE(same_patch_bits(cp_entry_value(q[1], true, format), q[1]));
  encode_cp_entry(root, 0, true, format, size, bytes);
  decode_cp_entry(bytes.data(), true, format, back);
  EXPECT_FALSE(same_patch_bits(back, root));  // the root's doubles are not all representable
  EXPECT_TRUE(same_patch_bits(back, cp_entry_value(root, true, format)));
  EXPECT_EQ(back.knots_u, root.knots_u);
}

TEST(CpEntryCodec, Fp32KernelValuesAreLosslessAndTheRootIsRounded) {
  expect_kernel_values_lossless(format_of(NumberFormat::fp32));
}

TEST(CpEntryCodec, FixedKernelValuesAreLosslessAndTheRootIsRounded) {
  expect_kernel_values_lossless(format_of(NumberFormat::fixed, 12, 40));
}

// ---- whole-chip runs in a child process ----

struct ChipRun {
  std::vector<TraceResult> rays;  // hit, t, patch, counters.stage_divisions, cp/path traffic
  nlohmann::json stats;             // stats.json of the run
};

ChipRun run_in_child(const std::vector<RationalPatch>& patches, const std::vector<Ray>& rays,
                     const IntersectParams& params, const ArchParams& arch, const std::string& tag) {
  const std::string dir = (std::filesystem::temp_directory_path() /
                           ("rbsim_entry_" + tag + "_" + std::to_string(::getpid())))
                              .string();
  std::filesystem::remove_all(dir);
  const std::string text = testing::text_from_child([&] {
    std::ostringstream out;
    out.precision(17);
    try {
      for (const TraceResult& r : run_chip(patches, rays, params, arch, TimingMode::lt, dir)) {
        std::uint64_t t_bits;
        std::memcpy(&t_bits, &r.t, sizeof t_bits);
        out << r.hit << ' ' << t_bits << ' ' << r.patch << ' ' << r.counters.stage_divisions
            << ' ' << r.cp.offchip_write_bytes << ' ' << r.cp.spills << ' '
            << r.path.offchip_write_bytes << ' ' << r.path.spills << "\n";
      }
    } catch (const std::exception& e) {
      out << "error " << e.what() << "\n";
    }
    return out.str();
  });
  ChipRun run;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("error", 0) == 0) {
      ADD_FAILURE() << tag << ": " << line;
      return run;
    }
    std::istringstream f(line);
    TraceResult r;
    std::uint64_t t_bits = 0;
    f >> r.hit >> t_bits >> r.patch >> r.counters.stage_divisions >> r.cp.offchip_write_bytes >>
        r.cp.spills >> r.path.offchip_write_bytes >> r.path.spills;
    std::memcpy(&r.t, &t_bits, sizeof t_bits);
    run.rays.push_back(r);
  }
  std::ifstream s(dir + "/stats.json");
  if (s) run.stats = nlohmann::json::parse(s);
  std::filesystem::remove_all(dir);
  return run;
}

// Every ray's hit, t (bits), patch and stage-division count equal the golden query's.
int expect_hits_golden(const std::vector<RationalPatch>& patches, const std::vector<Ray>& rays,
                       const IntersectParams& params, const ChipRun& run) {
  Scene scene;
  scene.add_shape(ShapeKind::patch, patches);
  fit_scene_to_chip(scene, ChipLimits{}, "expect_hits_golden");  // as run_chip splits them
  EXPECT_EQ(run.rays.size(), rays.size());
  int hits = 0;
  for (std::size_t i = 0; i < rays.size() && i < run.rays.size(); ++i) {
    SCOPED_TRACE("ray " + std::to_string(i));
    RayCounters counters;
    const SceneHit g = intersect_scene(scene, rays[i], params, counters);
    EXPECT_EQ(run.rays[i].hit, g.hit);
    EXPECT_EQ(run.rays[i].patch, g.patch);
    EXPECT_TRUE(same_bits(run.rays[i].t, g.t)) << run.rays[i].t << " vs " << g.t;
    EXPECT_EQ(run.rays[i].counters.stage_divisions, counters.stage_divisions);
    hits += g.hit ? 1 : 0;
  }
  return hits;
}

std::int64_t stat(const nlohmann::json& stats, const std::string& group, const std::string& name) {
  if (!stats.contains(group) || !stats.at(group).contains(name)) {
    ADD_FAILURE() << "no stat " << group << "." << name;
    return -1;
  }
  return stats.at(group).at(name).at("value").get<std::int64_t>();
}

struct Traffic {
  std::int64_t cp_bytes = 0, cp_spills = 0, path_bytes = 0;
};
Traffic traffic(const ChipRun& run) {
  Traffic t;
  for (const TraceResult& r : run.rays) {
    t.cp_bytes += r.cp.offchip_write_bytes;
    t.cp_spills += r.cp.spills;
    t.path_bytes += r.path.offchip_write_bytes;
  }
  return t;
}

TEST(ChipFormats, SpillingRunHitsGoldenInEveryFormatAndFp32MovesFewerBytes) {
  const std::vector<RationalPatch> patches = teapot();
  const std::vector<Ray> rays = grid_rays(patches, 24, 18);
  const ArchParams arch = load_arch_params(source_dir() + "/configs/arch/small_stack.yaml");
  const NumberFormat formats[] = {NumberFormat::fp64, NumberFormat::fp32, NumberFormat::fixed};
  std::vector<Traffic> t;
  std::vector<std::int64_t> spilled;
  for (NumberFormat f : formats) {
    SCOPED_TRACE(to_string(f));
    IntersectParams params;
    params.subdivision.arith = format_of(f);
    if (f == NumberFormat::fixed) params.subdivision.arith.remedy = FactorRemedy::both;
    const ChipRun run = run_in_child(patches, rays, params, arch, to_string(f));
    EXPECT_GT(expect_hits_golden(patches, rays, params, run), 0);
    t.push_back(traffic(run));
    ASSERT_FALSE(run.stats.is_null());
    spilled.push_back(stat(run.stats, "top.control_point_stack", "spilled_entries"));
    // Every spilled entry is one entry of the format's size (teapot: bicubic, no factors).
    EXPECT_EQ(stat(run.stats, "top.control_point_stack", "offchip_bytes_written"),
              spilled.back() *
                  static_cast<std::int64_t>(cp_entry_bytes(patches[0], false, params.subdivision.arith)));
    EXPECT_EQ(t.back().cp_bytes,
              stat(run.stats, "top.control_point_stack", "offchip_bytes_written"));
    EXPECT_GT(t.back().cp_spills, 0);
    std::printf("%s: cp off-chip bytes written %lld (%lld entries), path %lld\n", to_string(f),
                static_cast<long long>(t.back().cp_bytes), static_cast<long long>(spilled.back()),
                static_cast<long long>(t.back().path_bytes));
  }
  // fp32 entries are 10 + 128 + 256 = 394 bytes against 650: per spilled entry exactly
  // that ratio, and fewer bytes in all (the traversals differ a little with the boxes).
  ASSERT_EQ(t.size(), 3u);
  EXPECT_LT(t[1].cp_bytes, t[0].cp_bytes);
  EXPECT_EQ(t[0].cp_bytes * 394 * spilled[1], t[1].cp_bytes * 650 * spilled[0]);
  EXPECT_LT(t[2].cp_bytes, t[0].cp_bytes * spilled[2] / spilled[0] + 1);
}

void expect_stage_divisions(FactorRemedy remedy, bool expect_some) {
  const std::vector<RationalPatch> patches = make_sphere(Vec3(0.5, -0.25, 1.0), 1.5);
  const std::vector<Ray> rays = grid_rays(patches, 16, 12);
  IntersectParams params;
  params.subdivision.postpone_division = true;
  params.subdivision.arith = format_of(NumberFormat::fp32);
  params.subdivision.arith.remedy = remedy;
  // Postponed in fp32 the sphere's boxes turn 0/0 from depth 4 (arith_invalid), so the
  // newton leaf decides every leaf a miss; the paper's box estimate still answers hits
  // for the chip to match (the divisions counted here do not depend on the leaf).
  params.leaf = LeafEstimate::box;
  const ArchParams arch = load_arch_params(source_dir() + "/configs/arch/baseline.yaml");
  const ChipRun run = run_in_child(patches, rays, params, arch, "stage");
  EXPECT_GT(expect_hits_golden(patches, rays, params, run), 0);
  ASSERT_FALSE(run.stats.is_null());
  std::int64_t per_ray = 0;
  for (const TraceResult& r : run.rays) per_ray += r.counters.stage_divisions;
  const std::int64_t divisions = stat(run.stats, "top.subdivision.bisect_u", "stage_divisions");
  const std::int64_t cycles =
      stat(run.stats, "top.subdivision.bisect_u", "stage_division_cycles");
  EXPECT_EQ(divisions, per_ray);
  EXPECT_EQ(stat(run.stats, "top.subdivision.bisect_v0", "stage_divisions"), 0);
  if (expect_some) {
    EXPECT_GT(divisions, 0);
    // Each divides a 3 x 3 quadratic subpatch: 36 lane divisions on 4 pipelined dividers
    // of div_latency 12 = 12 + 8 cycles.
    EXPECT_EQ(cycles, divisions * (12 + 8));
  } else {
    EXPECT_EQ(divisions, 0);
    EXPECT_EQ(cycles, 0);
  }
}

TEST(ChipFormats, StageDivisionsAreTimedOnBisectU) {
  expect_stage_divisions(FactorRemedy::stage_division, true);
}

TEST(ChipFormats, NoStageDivisionsWithoutTheRemedy) {
  expect_stage_divisions(FactorRemedy::none, false);
}

}  // namespace
}  // namespace rbsim::tlm
