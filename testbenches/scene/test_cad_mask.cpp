// A real model's primary-hit mask through rbsim (golden scene query with trims, on the
// patches split to the baseline's 5 x 5 registers; the chip's hits are the golden model's
// bit for bit) against OpenCASCADE ray casting of the same B-rep. Label `cad` (loading
// the model through OCCT takes seconds).
#include <gtest/gtest.h>

#include <string>

#include "cad_mask.h"

namespace rbsim {
namespace {

TEST(CadMask, NistFtc06MatchesOcctRayCastingOutsideAOnePixelEdgeBand) {
  const std::string root = RBSIM_SOURCE_DIR;
  ::testing::internal::CaptureStderr();
  RunConfig config = load_run_config(root + "/scenes/nist_ftc_06.yaml",
                                     {"camera.width=96", "camera.height=72"});
  ::testing::internal::GetCapturedStderr();
  fit_run_to_chip(config, ChipLimits{5, 5});
  std::string name;
  int untransferred = 0;
  const TopoDS_Shape shape =
      read_brep_shape(root + "/data/cad/nist_ftc_06_asme1_rd.stp", name, untransferred);
  const cad_mask::Masks m = cad_mask::cast(config, shape);
  // Depths agree to 0.05 mm (the part is 300 mm wide) away from depth edges.
  const cad_mask::Comparison c = cad_mask::compare(m, 1, 0.05);
  EXPECT_EQ(c.mismatches_outside, 0) << c.mismatches << " mismatches in all";
  EXPECT_EQ(c.depth_outside, 0);
  EXPECT_GT(c.hits_both, 1000);   // the part fills about a fifth of the 96 x 72 frame
  EXPECT_GT(c.misses_both, 3000);
  // The trims matter: without them the through holes and the trimmed-away parts of the
  // faces' underlying planes and cylinders would be hit.
  RunConfig untrimmed = config;
  untrimmed.scene.patch_trim.clear();
  const cad_mask::Comparison u = cad_mask::compare(cad_mask::cast(untrimmed, shape), 1, 0.05);
  EXPECT_GT(u.mismatches_outside + u.depth_outside, 50);
}

}  // namespace
}  // namespace rbsim
