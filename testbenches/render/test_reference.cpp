// Reference-image regression: a small golden frame against committed
// images. Patch ids (the hit buffer that says which surface each pixel sees) must match
// exactly; the tone-mapped colours may move by a few 8-bit steps, the slack a different
// libm's pow/sqrt can cause. RBSIM_UPDATE_REFERENCE=1 rewrites the references instead
// (then review the diff of the images and commit them).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "render/image_io.h"
#include "render/renderer.h"
#include "render/run_config.h"
#include "engine/trace_engine.h"

namespace rbsim {
namespace {

const std::string kDir = std::string(RBSIM_SOURCE_DIR) + "/testbenches/render/reference/";

struct Netpbm {
  int width = 0, height = 0, maxval = 0;
  std::vector<unsigned char> data;
};

// Binary P5/P6 with no comments (what write_netpbm writes).
Netpbm read_netpbm(const std::string& path, const char* magic) {
  std::ifstream in(path, std::ios::binary);
  Netpbm img;
  std::string m;
  in >> m >> img.width >> img.height >> img.maxval;
  in.get();  // the single whitespace byte before the raster
  if (!in || m != magic) return Netpbm{};
  const int channels = m == "P6" ? 3 : 1;
  const int bytes = img.maxval > 255 ? 2 : 1;
  img.data.resize(static_cast<std::size_t>(img.width) * img.height * channels * bytes);
  in.read(reinterpret_cast<char*>(img.data.data()), static_cast<std::streamsize>(img.data.size()));
  if (!in) return Netpbm{};
  return img;
}

void write_netpbm(const std::string& path, const char* magic, int w, int h, int maxval,
                  const std::vector<unsigned char>& data) {
  std::ofstream out(path, std::ios::binary);
  out << magic << "\n" << w << " " << h << "\n" << maxval << "\n";
  out.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
}

// Patch id + 1 as 16-bit big-endian (0: miss): P5 with maxval 65535.
std::vector<unsigned char> patch_plane(const Frame& f) {
  std::vector<unsigned char> d;
  for (const PixelSample& p : f.pixels) {
    const auto v = static_cast<std::uint16_t>(static_cast<int>(p.patch) + 1);
    d.push_back(static_cast<unsigned char>(v >> 8));
    d.push_back(static_cast<unsigned char>(v & 0xff));
  }
  return d;
}

std::vector<unsigned char> colour_plane(const Frame& f) {
  std::vector<unsigned char> d;
  for (const PixelSample& p : f.pixels) {
    d.push_back(tone_map(p.r));
    d.push_back(tone_map(p.g));
    d.push_back(tone_map(p.b));
  }
  return d;
}

TEST(Reference, SmallGoldenFrameMatchesTheCommittedImages) {
  const RunConfig c = load_run_config(kDir + "reference.yaml");
  ASSERT_EQ(c.settings.camera.width, 48);
  GoldenEngine engine(c.scene, c.settings.intersect, c.settings.skip);
  const Frame f = render_frame(c, engine);
  ASSERT_FALSE(f.partial());
  const std::vector<unsigned char> patch = patch_plane(f), colour = colour_plane(f);
  const char* update = std::getenv("RBSIM_UPDATE_REFERENCE");
  if (update != nullptr && std::string(update) == "1") {
    write_netpbm(kDir + "reference_patch.pgm", "P5", f.width, f.height, 65535, patch);
    write_netpbm(kDir + "reference_color.ppm", "P6", f.width, f.height, 255, colour);
    GTEST_SKIP() << "references rewritten in " << kDir;
  }
  const Netpbm ref_patch = read_netpbm(kDir + "reference_patch.pgm", "P5");
  const Netpbm ref_colour = read_netpbm(kDir + "reference_color.ppm", "P6");
  ASSERT_EQ(ref_patch.width, f.width);
  ASSERT_EQ(ref_patch.height, f.height);
  ASSERT_EQ(ref_colour.width, f.width);
  ASSERT_EQ(ref_colour.height, f.height);

  int patch_diffs = 0, hits = 0, distinct_colours = 0;
  for (std::size_t i = 0; i < f.pixels.size(); ++i) {
    const int ref = ref_patch.data[2 * i] << 8 | ref_patch.data[2 * i + 1];
    const int got = patch[2 * i] << 8 | patch[2 * i + 1];
    if (ref != got) {
      if (++patch_diffs <= 5) {
        ADD_FAILURE() << "pixel (" << i % 48 << ", " << i / 48 << "): patch " << got - 1
                      << ", reference " << ref - 1;
      }
    }
    hits += got > 0 ? 1 : 0;
  }
  EXPECT_EQ(patch_diffs, 0);
  int worst = 0;
  for (std::size_t i = 0; i < colour.size(); ++i) {
    worst = std::max(worst, std::abs(colour[i] - ref_colour.data[i]));
    if (i >= 3 && colour[i] != colour[i - 3]) ++distinct_colours;
  }
  EXPECT_LE(worst, 3) << "largest 8-bit colour difference";
  // The reference is a real picture: most pixels hit something, colours vary.
  EXPECT_GT(hits, 48 * 36 / 2);
  EXPECT_GT(distinct_colours, 500);
}

}  // namespace
}  // namespace rbsim
