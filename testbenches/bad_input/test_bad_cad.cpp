// Damaged CAD files in process, each built here from a real file of data/: IGES files whose
// structure is broken (cut short, a stray section letter, a G line among the P lines, counts
// and pointers that disagree) are refused at their first bad line before this reader or
// OpenCASCADE reads them; STEP files cut before END-ISO-10303-21; likewise, and STEP entities
// OpenCASCADE could not transfer are counted by type. Every CAD file of data/ still loads.
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <regex>
#include <string>
#include <vector>

#include "problem_of.h"
#include "scene/cad_reader.h"
#include "scene/iges_reader.h"
#include "scene/input_error.h"
#include "temp_folder.h"

namespace {

namespace fs = std::filesystem;
using rbsim::InputError;
using rbsim::cli_test::slurp;

const fs::path kData = fs::path(RBSIM_SOURCE_DIR) / "data";

using rbsim::bad_input::problem_of;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t end = text.find('\n', pos);
    out.push_back(text.substr(pos, end - pos));
    pos = end == std::string::npos ? text.size() : end + 1;
  }
  return out;
}
std::string joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const std::string& l : lines) out += l + "\n";
  return out;
}
// 0-based index of the first line with `letter` in column 73.
std::size_t first_of(const std::vector<std::string>& lines, char letter) {
  for (std::size_t k = 0; k < lines.size(); ++k) {
    if (lines[k].size() > 72 && lines[k][72] == letter) return k;
  }
  return lines.size();
}

std::vector<fs::path> cad_files(const std::vector<std::string>& extensions) {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(kData)) {
    const std::string ext = e.path().extension().string();
    for (const std::string& x : extensions) {
      if (ext == x) out.push_back(e.path());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

// ---- IGES structure --------------------------------------------------------------------

TEST(IgesStructure, EveryRealFileIsWellFormedAlsoWithCrlfAndNoFinalNewline) {
  const std::vector<fs::path> files = cad_files({".igs", ".iges"});
  ASSERT_GE(files.size(), 5u);
  for (const fs::path& f : files) {
    SCOPED_TRACE(f.string());
    const std::string text = slurp(f);
    EXPECT_EQ(problem_of([&] { rbsim::check_iges_structure(text, "f.igs"); }), "(no error)");
    std::string crlf;
    for (const std::string& l : lines_of(text)) crlf += l + "\r\n";
    EXPECT_EQ(problem_of([&] { rbsim::check_iges_structure(crlf, "f.igs"); }), "(no error)");
    const std::string unterminated = text.substr(0, text.find_last_not_of("\n") + 1);
    EXPECT_EQ(problem_of([&] { rbsim::check_iges_structure(unterminated, "f.igs"); }),
              "(no error)");
  }
}

class IgesDamage : public ::testing::Test {
 protected:
  void SetUp() override {
    lines_ = lines_of(slurp(kData / "cad/bearing.iges"));
    ASSERT_GT(lines_.size(), 1000u);
    d_ = first_of(lines_, 'D');
    p_ = first_of(lines_, 'P');
    t_ = first_of(lines_, 'T');
    ASSERT_LT(d_, p_);
    ASSERT_LT(p_, t_);
  }
  static std::string problem(const std::string& text) {
    return problem_of([&] { rbsim::check_iges_structure(text, "b.igs"); });
  }
  // Line k (0-based) is physical line k + 1.
  static std::string at(std::size_t k, const std::string& what) {
    return "b.igs:" + std::to_string(k + 1) + ": " + what;
  }
  std::vector<std::string> lines_;
  std::size_t d_ = 0, p_ = 0, t_ = 0;
};

TEST_F(IgesDamage, CutAtTwoThirdsOfThePSectionIsRefusedAtTheCut) {
  const std::size_t cut = p_ + 2 * (t_ - p_) / 3;
  std::vector<std::string> head(lines_.begin(), lines_.begin() + static_cast<long>(cut));
  EXPECT_EQ(problem(joined(head)),
            at(cut - 1, "the file ends without the T (terminate) section: cut short?"));
  // Cut inside a line: that line is short.
  EXPECT_EQ(problem(joined(head) + lines_[cut].substr(0, 40)),
            at(cut, "line of 40 columns: columns 73-80 must hold the section letter and "
                    "sequence number"));
}

TEST_F(IgesDamage, StrayLetterInColumn73AndAGLineAmongThePLines) {
  std::vector<std::string> x = lines_;
  x[d_ + 10][72] = 'X';
  EXPECT_EQ(problem(joined(x)),
            at(d_ + 10, "column 73: expected a section letter S, G, D, P or T, got 'X'"));
  std::vector<std::string> g = lines_;
  g.insert(g.begin() + static_cast<long>(p_ + 100), lines_[d_ - 1]);  // the last G line
  EXPECT_EQ(problem(joined(g)), at(p_ + 100, "G line after the P section (order is S, G, D, P, T)"));
}

TEST_F(IgesDamage, SequenceNumbersCountsAndPointers) {
  std::vector<std::string> s = lines_;
  s[d_ - 1].replace(73, 7, "      9");
  EXPECT_EQ(problem(joined(s)), at(d_ - 1, "G section sequence number '9', expected " +
                                               std::to_string(d_ - first_of(lines_, 'G'))));
  // The T line's P count above the P lines there are (a cut at a line boundary that kept
  // the T line would look so).
  std::vector<std::string> t = lines_;
  t[t_].replace(25, 7, "9999999");
  EXPECT_EQ(problem(joined(t)), at(t_, "T section counts 9999999 P lines, the file has " +
                                           std::to_string(t_ - p_) + " (cut short?)"));
  t[t_].replace(24, 1, "Q");
  EXPECT_NE(problem(joined(t)).find("T section columns 25-32: expected 'P'"), std::string::npos);
  // A D entry pointing past the P section, a P line pointing at another D entry.
  std::vector<std::string> d = lines_;
  d[d_].replace(8, 8, "  999999");
  EXPECT_NE(problem(joined(d)).find(at(d_, "D entry 1: parameter data lines 999999..")),
            std::string::npos)
      << problem(joined(d));
  std::vector<std::string> p = lines_;
  p[p_].replace(65, 7, "      3");
  EXPECT_EQ(problem(joined(p)), at(p_, "P line belongs to D entry '3', expected 1 (columns 66-72)"));
}

TEST_F(IgesDamage, BothReadersRefuseTheDamageBeforeReadingEntities) {
  std::vector<std::string> x = lines_;
  x[d_ + 10][72] = 'X';
  EXPECT_EQ(problem_of([&] { rbsim::parse_iges(joined(x), "b.igs"); }),
            at(d_ + 10, "column 73: expected a section letter S, G, D, P or T, got 'X'"));
  if (!rbsim::occt_available()) GTEST_SKIP() << "built without OpenCASCADE";
  const fs::path dir = fs::temp_directory_path() / ("rbsim_bad_cad_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "b.igs").string();
  std::ofstream(path) << joined(x);
  EXPECT_EQ(problem_of([&] { rbsim::load_brep(path); }),
            path + ":" + std::to_string(d_ + 11) +
                ": column 73: expected a section letter S, G, D, P or T, got 'X'");
  fs::remove_all(dir);
}

// ---- STEP ------------------------------------------------------------------------------

class StepDamage : public rbsim::cli_test::TempFolderTest {
 protected:
  void SetUp() override {
    if (!rbsim::occt_available()) GTEST_SKIP() << "built without OpenCASCADE";
    TempFolderTest::SetUp();
    text_ = slurp(kData / "cad/linkrods.step");
    ASSERT_GT(text_.size(), 10000u);
  }
  // linkrods.step with `extra` entities before its final ENDSEC.
  std::string with(const std::string& extra) const {
    const std::size_t end = text_.rfind("ENDSEC;");
    return text_.substr(0, end) + extra + text_.substr(end);
  }
  std::string text_;
};

TEST_F(StepDamage, CutBeforeTheEndIsRefusedAtTheLastLine) {
  const std::string cut = text_.substr(0, text_.size() * 2 / 3);
  const std::string path = write("cut.step", cut);
  const int last = static_cast<int>(std::count(cut.begin(), cut.end(), '\n')) + 1;
  EXPECT_EQ(problem_of([&] { rbsim::load_brep(path); }),
            path + ":" + std::to_string(last) +
                ": the file ends without END-ISO-10303-21;: cut short?");
  // The end line gone, the rest whole.
  const std::string no_end = text_.substr(0, text_.rfind("END-ISO-10303-21;"));
  EXPECT_NE(problem_of([&] { rbsim::load_brep(write("no_end.step", no_end)); })
                .find(": the file ends without END-ISO-10303-21;"),
            std::string::npos);
}

// OCCT recurses without end on an ORIENTED_EDGE whose edge element is missing or is an
// ORIENTED_EDGE (in its parse's own checks already: the stack overflows, the fuzz target's
// crash). Both are refused at the edge's line before OCCT checks or transfers anything;
// the fuzz inputs too (the second with a stray quote that another scan reads differently).
TEST_F(StepDamage, AnOrientedEdgeWithoutItsEdgeIsRefusedAtItsLine) {
  static const std::regex oriented(R"(#(\d+) = ORIENTED_EDGE\('',\*,\*,#(\d+),)");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(text_, m, oriented));
  const std::size_t at = static_cast<std::size_t>(m.position(0));
  const int line = static_cast<int>(std::count(text_.begin(), text_.begin() + static_cast<long>(at), '\n')) + 1;
  const std::string edge = m.str(1);
  const std::string problem = ": ORIENTED_EDGE #" + edge +
                              ": its edge element is missing or is an ORIENTED_EDGE (ISO 10303-42, rule "
                              "WR1: an edge of an edge)";
  std::string missing = text_;
  missing.replace(at, static_cast<std::size_t>(m.length(0)), "#" + edge + " = ORIENTED_EDGE('',*,*,#99998,");
  const std::string path = write("missing.step", missing);
  EXPECT_EQ(problem_of([&] { rbsim::load_brep(path); }), path + ":" + std::to_string(line) + problem);
  std::string nested = text_;
  nested.replace(at, static_cast<std::size_t>(m.length(0)), "#" + edge + " = ORIENTED_EDGE('',*,*,#" + edge + ",");
  const std::string self = write("self.step", nested);
  EXPECT_EQ(problem_of([&] { rbsim::load_brep(self); }), self + ":" + std::to_string(line) + problem);
  for (const char* name : {"crash-occt-undefined-edge-element.stp", "crash-occt-undefined-edge-element-2.stp"}) {
    const std::string crash = (kData.parent_path() / "fuzz/step/corpus" / name).string();
    EXPECT_EQ(problem_of([&] { rbsim::load_brep(crash); }),
              crash + ":59: ORIENTED_EDGE #104: its edge element is missing or is an ORIENTED_EDGE (ISO "
                      "10303-42, rule WR1: an edge of an edge)");
  }
}

// OCCT's transfer recurses without end on a curve defined through itself (StepToGeom::MakeCurve
// on a SURFACE_CURVE whose 3-D curve is itself: the fuzz target's crash, SIGSEGV in rbsim
// run too). A reference cycle among representation items is refused at the line of the
// entity where it closes, before OCCT transfers anything; longer cycles too.
TEST_F(StepDamage, ACurveDefinedThroughItselfIsRefusedAtItsLine) {
  const auto line_of = [](const std::string& text, const std::string& tag) {
    const std::size_t at = text.find(tag);
    return static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n')) + 1;
  };
  std::string self = text_;
  const std::string curve = "#23 = SURFACE_CURVE('',#24,";
  ASSERT_NE(self.find(curve), std::string::npos);
  self.replace(self.find(curve), curve.size(), "#23 = SURFACE_CURVE('',#23,");
  const std::string path = write("self.step", self);
  EXPECT_EQ(problem_of([&] { rbsim::load_brep(path); }),
            path + ":" + std::to_string(line_of(self, "#23 = SURFACE_CURVE")) +
                ": SURFACE_CURVE #23 is defined through itself (#23 -> #23): geometry and topology "
                "cannot refer to themselves (ISO 10303-42)");
  // Two curves, each the other's 3-D curve: the cycle is named through both.
  std::string two = text_;
  const std::string second = "#81 = SURFACE_CURVE('',#82,";
  ASSERT_NE(two.find(second), std::string::npos);
  two.replace(two.find(curve), curve.size(), "#23 = SURFACE_CURVE('',#81,");
  two.replace(two.find(second), second.size(), "#81 = SURFACE_CURVE('',#23,");
  const std::string pair = write("pair.step", two);
  EXPECT_EQ(problem_of([&] { rbsim::load_brep(pair); }),
            pair + ":" + std::to_string(line_of(two, "#23 = SURFACE_CURVE")) +
                ": SURFACE_CURVE #23 is defined through itself (#23 -> #81 -> #23): geometry and "
                "topology cannot refer to themselves (ISO 10303-42)");
  // The fuzz inputs (mutated boxes).
  struct Crash {
    const char* name;
    int line;
    int label;
  };
  for (const Crash& c : {Crash{"crash-occt-curve-cycle.stp", 75, 59}, Crash{"crash-occt-curve-cycle-2.stp", 122, 87}}) {
    const std::string crash = (kData.parent_path() / "fuzz/step/corpus" / c.name).string();
    const std::string label = "#" + std::to_string(c.label);
    EXPECT_EQ(problem_of([&] { rbsim::load_brep(crash); }),
              crash + ":" + std::to_string(c.line) + ": SURFACE_CURVE " + label +
                  " is defined through itself (" + label + " -> " + label +
                  "): geometry and topology cannot refer to themselves (ISO 10303-42)");
  }
  // OCCT's own listing of a SURFACE_CURVE's references faults on one without its associated
  // geometry (the check's first version aborted the process there): the check follows
  // nothing from it, and the transfer loses the faces as before.
  const std::string null_geometry =
      (kData.parent_path() / "fuzz/step/corpus/crash-occt-null-associated-geometry.stp").string();
  EXPECT_EQ(problem_of([&] { rbsim::load_brep(null_geometry); })
                .rfind(null_geometry + ": the file holds no faces: 17 entities not transferred (", 0),
            0u);
}

TEST_F(StepDamage, EntitiesThatFailAreCountedByType) {
  // Two faces whose surface is missing: the model loses them.
  std::string faces = text_;
  for (int k = 0; k < 2; ++k) {
    static const std::regex face(R"((#\d+ = ADVANCED_FACE\('[^']*',\([^)]*\),)#\d+(,\.[TF]\.\);))");
    std::smatch m;
    const std::string rest = faces.substr(k == 0 ? 0 : faces.find("#99999,.") + 1);
    ASSERT_TRUE(std::regex_search(rest, m, face));
    const std::size_t at = faces.size() - rest.size() + static_cast<std::size_t>(m.position(0));
    faces.replace(at, static_cast<std::size_t>(m.length(0)), m.str(1) + "#99999" + m.str(2));
  }
  const rbsim::BrepModel lost_faces = rbsim::load_brep(write("faces.step", faces));
  EXPECT_EQ(lost_faces.faces, 35);
  ASSERT_EQ(lost_faces.warnings.size(), 1u);
  EXPECT_EQ(lost_faces.warnings[0],
            dir_.string() + "/faces.step: 2 entities not transferred (ADVANCED_FACE \u00d72)");
  // A second product whose solid is missing: a root without faces.
  const std::string product =
      "#90001=PRODUCT('broken','broken','void',(#3));\n"
      "#90002=PRODUCT_DEFINITION_FORMATION('ID','void',#90001);\n"
      "#90003=PRODUCT_DEFINITION('void','void',#90002,#10);\n"
      "#90004=PRODUCT_DEFINITION_SHAPE('void','void',#90003);\n"
      "#90005=SHAPE_DEFINITION_REPRESENTATION(#90004,#90006);\n"
      "#90006=ADVANCED_BREP_SHAPE_REPRESENTATION('',(#90007),#18620);\n"
      "#90007=MANIFOLD_SOLID_BREP('',#90099);\n";
  const rbsim::BrepModel lost_root = rbsim::load_brep(write("root.step", with(product)));
  EXPECT_EQ(lost_root.faces, 37);
  ASSERT_EQ(lost_root.warnings.size(), 1u);
  EXPECT_EQ(lost_root.warnings[0], dir_.string() +
                                       "/root.step: 2 entities not transferred "
                                       "(MANIFOLD_SOLID_BREP \u00d71, PRODUCT_DEFINITION \u00d71)");
}

TEST_F(StepDamage, NoFaceSurvivingIsAnErrorNamingWhatWasLost) {
  // The one product's representation names a solid that is not in the file.
  std::string broken = text_;
  const std::string rep = "#11 = ADVANCED_BREP_SHAPE_REPRESENTATION('',(#12),#18620);";
  ASSERT_NE(broken.find(rep), std::string::npos);
  broken.replace(broken.find(rep), rep.size(),
                 "#11 = ADVANCED_BREP_SHAPE_REPRESENTATION('',(#99999),#18620);");
  const std::string path = write("none.step", broken);
  const std::string problem = problem_of([&] { rbsim::load_brep(path); });
  EXPECT_TRUE(std::regex_search(problem, std::regex("^" + path + ": .*1 entities not transferred "
                                                    "\\(PRODUCT_DEFINITION \u00d71\\)$")))
      << problem;
}

TEST_F(StepDamage, AFaultInsideOpenCascadeIsAnErrorNotACrash) {
  // Found by the step fuzz target: OCCT 7.6's transfer dereferences a null point (SIGSEGV)
  // on this file; OcctSignals turns the fault into a failed root.
  const std::string path =
      write("fault.stp", slurp(fs::path(RBSIM_SOURCE_DIR) /
                               "fuzz/step/corpus/crash-occt-null-cartesian-point.stp"));
  const std::string problem = problem_of([&] { rbsim::load_brep(path); });
  EXPECT_EQ(problem.rfind(path + ": no shape could be read from the file: ", 0), 0u) << problem;
  // rbsim's own signal handlers are back: SIGINT is not OCCT's afterwards.
  struct sigaction now = {};
  sigaction(SIGINT, nullptr, &now);
  EXPECT_EQ(now.sa_handler, SIG_DFL);
}

// ---- every CAD file of data/ ------------------------------------------------------------

TEST(CadData, EveryFileLoadsWithoutWarnings) {
  if (!rbsim::occt_available()) GTEST_SKIP() << "built without OpenCASCADE";
  const std::vector<fs::path> files = cad_files({".stp", ".step", ".igs", ".iges"});
  ASSERT_GE(files.size(), 8u);
  for (const fs::path& f : files) {
    SCOPED_TRACE(f.string());
    if (f.filename() == "OCC26138_Torus.igs") continue;  // its degree-12 face: surfaces reader
    const rbsim::BrepModel m = rbsim::load_brep(f.string());
    EXPECT_GT(m.patches.size(), 0u);
    EXPECT_EQ(m.warnings.size(), 0u) << (m.warnings.empty() ? "" : m.warnings[0]);
  }
}

}  // namespace
