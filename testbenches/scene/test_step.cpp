// STEP / IGES B-reps through OpenCASCADE (cad_reader.h): a small holed block made and
// written here, then read back (face count, bounding box, every surface type converted
// to an exact NURBS patch); trims against OCCT's own face classifier on that block and
// on a real model; malformed files.
#include <gtest/gtest.h>

#include <signal.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <BRepAlgoAPI_Cut.hxx>
#include <BRepAlgoAPI_Fuse.hxx>
#include <BRepBuilderAPI_NurbsConvert.hxx>
#include <BRepPrimAPI_MakeBox.hxx>
#include <BRepPrimAPI_MakeCone.hxx>
#include <BRepPrimAPI_MakeCylinder.hxx>
#include <BRepPrimAPI_MakeSphere.hxx>
#include <BRepTools.hxx>
#include <BRepTopAdaptor_FClass2d.hxx>
#include <BRep_Tool.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_Printer.hxx>
#include <STEPControl_Writer.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>
#include <gp_Ax2.hxx>

#include <glm/geometric.hpp>

#include "scene/cad_occt.h"
#include "scene/cad_reader.h"
#include "golden/evaluate.h"
#include "scene/input_error.h"
#include "scene/scene.h"
#include "temp_folder.h"

namespace rbsim {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir() {
  const fs::path dir = fs::temp_directory_path() / ("rbsim_step_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

// A 40 x 30 x 10 mm block with a through hole (r 5 at x 12, y 15), a conical pocket
// (radius 2 at its flat bottom z = 4, 6 at the top) and a spherical dimple on top: planes,
// a cylinder, a cone, a sphere.
TopoDS_Shape holed_block() {
  TopoDS_Shape s = BRepPrimAPI_MakeBox(40.0, 30.0, 10.0).Shape();
  s = BRepAlgoAPI_Cut(s, BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(12, 15, -1), gp::DZ()), 5.0, 12.0).Shape()).Shape();
  s = BRepAlgoAPI_Cut(s, BRepPrimAPI_MakeCone(gp_Ax2(gp_Pnt(28, 10, 4), gp::DZ()), 2.0, 6.0, 6.01).Shape()).Shape();
  s = BRepAlgoAPI_Cut(s, BRepPrimAPI_MakeSphere(gp_Pnt(30, 22, 12), 4.0).Shape()).Shape();
  return s;
}

std::string write_step(const TopoDS_Shape& shape, const std::string& name) {
  // The writer's statistics go to stdout like every OCCT message: silenced, as rbsim does.
  Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_Printer));
  const fs::path path = temp_dir() / name;
  STEPControl_Writer writer;
  writer.Transfer(shape, STEPControl_AsIs);
  EXPECT_EQ(writer.Write(path.string().c_str()), IFSelect_RetDone);
  return path.string();
}

void test_interrupt_handler(int) {}

// A read's scope hands the fault signals to OCCT (a fault in a hostile file becomes a failed
// root) but keeps rbsim's interrupt and termination handlers: Ctrl-C or a sweep's SIGTERM
// during a long read stop rbsim, where OCCT's handler made them a failure of the file (or an
// abort). Every handler is back on leaving.
TEST(OcctSignals, FaultsGoToOcctInterruptsStayRbsims) {
  const int kept[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT};
  struct sigaction mine {};
  mine.sa_handler = test_interrupt_handler;
  sigemptyset(&mine.sa_mask);
  struct sigaction before[NSIG] = {};
  for (int s = 1; s < NSIG; ++s) sigaction(s, nullptr, &before[s]);
  for (int s : kept) sigaction(s, &mine, nullptr);
  const auto handler_of = [](int s) {
    struct sigaction a {};
    sigaction(s, nullptr, &a);
    return (a.sa_flags & SA_SIGINFO) != 0 ? reinterpret_cast<void*>(a.sa_sigaction)
                                          : reinterpret_cast<void*>(a.sa_handler);
  };
  const void* segv_before = handler_of(SIGSEGV);
  {
    const rbsim::OcctSignals scope;
    for (int s : kept) EXPECT_EQ(handler_of(s), reinterpret_cast<void*>(test_interrupt_handler)) << s;
    EXPECT_NE(handler_of(SIGSEGV), segv_before);  // OCCT's
  }
  for (int s : kept) EXPECT_EQ(handler_of(s), reinterpret_cast<void*>(test_interrupt_handler)) << s;
  EXPECT_EQ(handler_of(SIGSEGV), segv_before);
  for (int s = 1; s < NSIG; ++s) sigaction(s, &before[s], nullptr);
}

TEST(StepImport, SmallModelFacesBoundsAndSurfaceTypes) {
  const std::string path = write_step(holed_block(), "block.stp");
  const BrepModel m = load_brep(path);
  // 6 block faces and the pocket's flat bottom, the hole's cylinder, the pocket's cone,
  // the dimple's sphere.
  EXPECT_EQ(m.faces, 10);
  EXPECT_EQ(m.patches.size(), 10u);
  EXPECT_EQ(m.unsupported, 0);
  EXPECT_EQ(m.surface_types.at("plane"), 7);
  EXPECT_EQ(m.surface_types.at("cylinder"), 1);
  EXPECT_EQ(m.surface_types.at("cone"), 1);
  EXPECT_EQ(m.surface_types.at("sphere"), 1);
  EXPECT_FALSE(m.name.empty());
  // Bounding box of the patches' surface points (inside their trims): the block.
  Vec3 lo(1e30), hi(-1e30);
  int inside = 0;
  for (std::size_t f = 0; f < m.patches.size(); ++f) {
    const RationalPatch& p = m.patches[f];
    const Trim& t = m.trims[f];
    ASSERT_FALSE(t.chains.empty()) << "face " << f << " has no trim";
    for (int i = 0; i <= 40; ++i) {
      for (int j = 0; j <= 40; ++j) {
        const double u = p.u_min() + (p.u_max() - p.u_min()) * i / 40.0;
        const double v = p.v_min() + (p.v_max() - p.v_min()) * j / 40.0;
        if (!t.contains(u, v)) continue;
        ++inside;
        const Vec3 q = evaluate_point(p, u, v);
        lo = glm::min(lo, q);
        hi = glm::max(hi, q);
        // Exact conversion: the NURBS point lies on the analytic surface it came from.
        const double r_hole = std::hypot(q.x - 12.0, q.y - 15.0);
        const double r_dimple = glm::length(q - Vec3(30, 22, 12));
        const bool on_plane = std::abs(q.x) < 1e-9 || std::abs(q.x - 40) < 1e-9 ||
                              std::abs(q.y) < 1e-9 || std::abs(q.y - 30) < 1e-9 ||
                              std::abs(q.z) < 1e-9 || std::abs(q.z - 10) < 1e-9 ||
                              std::abs(q.z - 4) < 1e-9;
        // Cone: radius 2 at z = 4 to 6 at z = 10.01 around (28, 10).
        const double r_cone = std::hypot(q.x - 28.0, q.y - 10.0);
        const double cone_r = 2.0 + 4.0 * (q.z - 4.0) / 6.01;
        const bool on_surface = on_plane || std::abs(r_hole - 5.0) < 1e-9 ||
                                std::abs(r_dimple - 4.0) < 1e-9 ||
                                std::abs(r_cone - cone_r) < 1e-9;
        EXPECT_TRUE(on_surface) << "face " << f << " (" << q.x << ", " << q.y << ", " << q.z << ")";
      }
    }
  }
  EXPECT_GT(inside, 2000);
  EXPECT_NEAR(lo.x, 0.0, 0.05);
  EXPECT_NEAR(lo.y, 0.0, 0.05);
  EXPECT_NEAR(lo.z, 0.0, 0.05);
  EXPECT_NEAR(hi.x, 40.0, 0.05);
  EXPECT_NEAR(hi.y, 30.0, 0.05);
  EXPECT_NEAR(hi.z, 10.0, 0.05);
}

// Distance from (u, v) to the nearest trim chain segment.
double distance_to_trim(const Trim& t, double u, double v) {
  double best = 1e300;
  const glm::dvec2 p(u, v);
  for (const auto& chain : t.chains) {
    for (std::size_t i = 1; i < chain.size(); ++i) {
      const glm::dvec2 a = chain[i - 1], d = chain[i] - a;
      const double len2 = glm::dot(d, d);
      const double s = len2 > 0.0 ? std::clamp(glm::dot(p - a, d) / len2, 0.0, 1.0) : 0.0;
      best = std::min(best, glm::length(p - (a + s * d)));
    }
  }
  return best;
}

struct ClassifierCount {
  int agree = 0, disagree = 0, band = 0, in = 0, out = 0;
};

// Every face on an N x N grid of its patch's domain: Trim::contains against
// BRepTopAdaptor_FClass2d on the NURBS face, except points within `band` trim tolerances
// of a trim curve (where either answer is allowed).
ClassifierCount compare_with_classifier(const TopoDS_Shape& shape, int n, double band) {
  ClassifierCount c;
  for (TopExp_Explorer ex(shape, TopAbs_FACE); ex.More(); ex.Next()) {
    const TopoDS_Face face = TopoDS::Face(ex.Current());
    const ConvertedFace f = convert_face(face);
    // OCCT's own conversion, whose face has the patch's (u, v): the reference.
    const TopoDS_Face nurbs = TopoDS::Face(BRepBuilderAPI_NurbsConvert(face, true).Shape());
    const BRepTopAdaptor_FClass2d classifier(nurbs, 1e-9);
    const RationalPatch& p = f.patch;
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; j <= n; ++j) {
        const double u = p.u_min() + (p.u_max() - p.u_min()) * (i + 0.37) / (n + 1.0);
        const double v = p.v_min() + (p.v_max() - p.v_min()) * (j + 0.61) / (n + 1.0);
        if (distance_to_trim(f.trim, u, v) <= band * f.trim.tolerance) {
          ++c.band;
          continue;
        }
        const double u_face = f.reversed ? f.u_sum - u : u;
        const TopAbs_State s = classifier.Perform(gp_Pnt2d(u_face, v));
        if (s == TopAbs_ON) {
          ++c.band;
          continue;
        }
        const bool occt_in = s == TopAbs_IN;
        (occt_in ? c.in : c.out)++;
        (occt_in == f.trim.contains(u, v) ? c.agree : c.disagree)++;
      }
    }
  }
  return c;
}

TEST(StepTrims, AgreeWithTheOcctClassifierOutsideTheToleranceBandOnTheBlock) {
  const ClassifierCount c = compare_with_classifier(holed_block(), 60, 2.0);
  EXPECT_EQ(c.disagree, 0);
  EXPECT_GT(c.in, 5000);
  EXPECT_GT(c.out, 1000);  // the holes and the rest of each face's surface
}

TEST(StepTrims, AgreeWithTheOcctClassifierOnARealModel) {
  // NIST FTC-06: 144 trimmed planes, cylinders, cones, spheres and tori, 39 holes.
  std::string name;
  int untransferred = 0;
  const TopoDS_Shape shape = read_brep_shape(
      std::string(RBSIM_SOURCE_DIR) + "/data/cad/nist_ftc_06_asme1_rd.stp", name, untransferred);
  const ClassifierCount c = compare_with_classifier(shape, 24, 2.0);
  EXPECT_EQ(c.disagree, 0);
  EXPECT_GT(c.in, 20000);
  EXPECT_GT(c.out, 5000);
}

// convert_face_directly against OCCT's NurbsConvert on every face: the same patch bit for
// bit, and trims that agree within their tolerance both ways (every point of one within two
// tolerances of the other's polylines). `direct_faces`: how many faces took the direct way.
void compare_conversions(const TopoDS_Shape& shape, int& faces, int& direct_faces) {
  faces = direct_faces = 0;
  for (TopExp_Explorer ex(shape, TopAbs_FACE); ex.More(); ex.Next()) {
    const TopoDS_Face face = TopoDS::Face(ex.Current());
    ++faces;
    const std::optional<ConvertedFace> direct = convert_face_directly(face);
    if (!direct) continue;
    ++direct_faces;
    const ConvertedFace reference = convert_face_by_nurbs_convert(face);
    SCOPED_TRACE("face " + std::to_string(faces));
    EXPECT_EQ(direct->reversed, reference.reversed);
    EXPECT_EQ(direct->u_sum, reference.u_sum);
    EXPECT_EQ(direct->patch.knots_u, reference.patch.knots_u);
    EXPECT_EQ(direct->patch.knots_v, reference.patch.knots_v);
    ASSERT_EQ(direct->patch.points.size(), reference.patch.points.size());
    for (std::size_t i = 0; i < direct->patch.points.size(); ++i) {
      EXPECT_EQ(direct->patch.points[i], reference.patch.points[i]) << "control point " << i;
    }
    const double tol = std::max(direct->trim.tolerance, reference.trim.tolerance);
    for (const ConvertedFace* a : {&*direct, &reference}) {
      const Trim& other = a == &*direct ? reference.trim : direct->trim;
      double worst = 0.0;
      for (const auto& chain : a->trim.chains) {
        for (const glm::dvec2& p : chain) worst = std::max(worst, distance_to_trim(other, p.x, p.y));
      }
      EXPECT_LE(worst, 2.0 * tol) << (a == &*direct ? "direct" : "NurbsConvert")
                                  << " trim point off the other's polylines";
    }
  }
}

TEST(StepConvert, DirectConversionEqualsNurbsConvertOnTheBlockAndARealModel) {
  int faces = 0, direct = 0;
  compare_conversions(holed_block(), faces, direct);
  EXPECT_EQ(direct, faces);  // planes, a cylinder, a cone, a sphere: all direct
  std::string name;
  int untransferred = 0;
  const TopoDS_Shape nist = read_brep_shape(
      std::string(RBSIM_SOURCE_DIR) + "/data/cad/nist_ftc_06_asme1_rd.stp", name, untransferred);
  compare_conversions(nist, faces, direct);
  std::printf("NIST FTC-06: %d of %d faces converted directly\n", direct, faces);
  EXPECT_EQ(faces, 144);
  EXPECT_EQ(direct, 144);  // with its 4 whole-period cylinders (segments of periodic arcs)
}

TEST(StepScene, TrimsTravelWithThePatchesAndNameTheModel) {
  const std::string path = write_step(holed_block(), "scene_block.stp");
  ::testing::internal::CaptureStderr();
  const Scene scene = parse_scene("shapes:\n  - step: {file: " + path +
                                      ", transform: {scale: 0.1}}\n",
                                  (temp_dir() / "s.yaml").string());
  const std::string err = ::testing::internal::GetCapturedStderr();
  ASSERT_EQ(scene.patches.size(), 10u);
  EXPECT_EQ(scene.trims.size(), 10u);
  ASSERT_EQ(scene.shapes.size(), 1u);
  EXPECT_EQ(scene.shapes[0].kind, ShapeKind::step);
  EXPECT_FALSE(scene.shapes[0].model.empty());
  EXPECT_NE(err.find("10 faces"), std::string::npos) << err;
  EXPECT_NEAR(scene.bounds.hi.x, 4.0, 0.01);  // scaled from 40 mm
  // A ray down through the hole's centre hits nothing (the top and bottom faces' patches
  // are whole planes, trimmed); one beside it hits the top face at z = 1.
  Ray through;
  through.origin = Vec3(1.2, 1.5, 5.0);
  through.direction = Vec3(0.0, 0.0, -1.0);
  IntersectParams params;
  RayCounters c1, c2;
  EXPECT_FALSE(intersect_scene(scene, through, params, c1).hit);
  Ray beside = through;
  beside.origin = Vec3(0.3, 0.5, 5.0);
  const SceneHit h = intersect_scene(scene, beside, params, c2);
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.point.z, 1.0, 1e-6);
}

void expect_input_error(const std::string& path, const std::string& text) {
  try {
    load_brep(path);
    FAIL() << "no error for " << path;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), path);
    EXPECT_NE(e.problem().find(text), std::string::npos) << e.what();
  }
}

TEST(StepErrors, MalformedEmptyTruncatedAndFacelessFilesAreInputErrors) {
  const fs::path dir = temp_dir();
  std::ofstream(dir / "garbage.stp") << "this is not ISO 10303-21\n";
  expect_input_error((dir / "garbage.stp").string(), "not a readable STEP file");
  std::ofstream(dir / "empty.step");
  expect_input_error((dir / "empty.step").string(), "not a readable STEP file");
  // A STEP file with one point and no shape.
  std::ofstream(dir / "point.stp")
      << "ISO-10303-21;\nHEADER;\nFILE_DESCRIPTION((''),'2;1');\nFILE_NAME('p','',(''),(''),'','','');\n"
         "FILE_SCHEMA(('AUTOMOTIVE_DESIGN'));\nENDSEC;\nDATA;\n#1=CARTESIAN_POINT('',(0.,0.,0.));\n"
         "ENDSEC;\nEND-ISO-10303-21;\n";
  expect_input_error((dir / "point.stp").string(), "no shape");
  // The first half of a real model: cut mid-entity.
  const std::string text =
      cli_test::slurp(std::string(RBSIM_SOURCE_DIR) + "/data/cad/nist_ftc_06_asme1_rd.stp");
  ASSERT_FALSE(text.empty());
  std::ofstream(dir / "truncated.stp") << text.substr(0, text.size() / 2);
  EXPECT_THROW(load_brep((dir / "truncated.stp").string()), InputError);
  expect_input_error((dir / "block.txt").string(), "expected a .stp");
  expect_input_error((dir / "missing.stp").string(), "no such file");
}

}  // namespace
}  // namespace rbsim
