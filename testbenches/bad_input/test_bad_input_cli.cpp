// Hostile and careless input through the real executable: each test is one way of
// misusing rbsim, and each must end in one `rbsim: error: WHERE: problem` line (exit 2 for
// bad input, non-zero for an environment failure), no output or temporary left behind, and
// no file a user wrote changed.
#include <gtest/gtest.h>

#include <signal.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli_harness.h"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using Result = rbsim::cli_test::CommandResult;
using rbsim::cli_test::slurp;
using rbsim::cli_test::lines_of;

const char* const kRays = "ox,oy,oz,dx,dy,dz\n0.1,0.2,5,0,0,-1\n3,3,5,0,0,-1\n";
const char* const kSphere = "shapes:\n  - sphere: {center: [0, 0, 0], radius: 1}\n";
// A run of a few milliseconds: one sphere, 16x16 pixels, golden model.
const char* const kTinyRun =
    "shapes:\n"
    "  - sphere: {center: [0, 0, 0], radius: 1}\n"
    "lights:\n"
    "  - point: {position: [0, 4, 4]}\n"
    "camera: {width: 16, height: 16, position: [0, 0, 5], look_at: [0, 0, 0], up: [0, 1, 0]}\n"
    "render: {model: golden}\n";

class BadInput : public rbsim::cli_test::CliTest {
 protected:
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  Result rays(const std::string& scene_text, const std::string& extra = "") {
    write("s.yaml", scene_text);
    write("r.csv", kRays);
    return rbsim("rays --scene s.yaml --rays r.csv --out o.csv " + extra);
  }

  // Exit `code`, exactly one stderr line "rbsim: error: ..." matching `pattern`.
  static void expect_error(const Result& r, const std::string& pattern, int code = 2) {
    EXPECT_EQ(r.code, code) << r.err;
    const auto lines = lines_of(r.err);
    ASSERT_EQ(lines.size(), 1u) << r.err;
    EXPECT_TRUE(std::regex_search(lines[0], std::regex("^rbsim: error: " + pattern)))
        << lines[0] << "\n  expected: rbsim: error: " << pattern;
  }

  // A scene whose one shape is `kind: {file: NAME}`, through `rbsim run` (kTinyRun's
  // lights and camera) and `rbsim rays`: each one error matching `pattern`, nothing written.
  void expect_cad_refused(const std::string& kind, const std::string& name,
                          const std::string& pattern) {
    const std::string shape = "shapes:\n  - " + kind + ": {file: " + name + "}\n";
    write("run.yaml", shape + std::string(kTinyRun).substr(std::string(kTinyRun).find("lights:")));
    expect_error(rbsim("run run.yaml --no-html --no-progress --out out"), pattern);
    EXPECT_FALSE(fs::exists(dir_ / "out"));
    write("s.yaml", shape);
    write("r.csv", kRays);
    expect_error(rbsim("rays --scene s.yaml --rays r.csv --out o.csv"), pattern);
    expect_only({name, "run.yaml", "s.yaml", "r.csv"});
  }

  bool has_entry(const std::string& fragment) const {
    for (const auto& e : fs::recursive_directory_iterator(dir_)) {
      if (e.path().filename().string().find(fragment) != std::string::npos) return true;
    }
    return false;
  }
  bool has_temporaries() const { return has_entry(".tmp-") || has_entry(".old-"); }

  // Nothing in the folder but the inputs: no output, no temporary (*.tmp-*, *.old-*).
  void expect_only(const std::vector<std::string>& inputs) const {
    for (const auto& e : fs::recursive_directory_iterator(dir_)) {
      const std::string rel = fs::relative(e.path(), dir_).string();
      bool known = false;
      for (const std::string& in : inputs) known = known || rel == in || rel.rfind(in + "/", 0) == 0;
      EXPECT_TRUE(known) << "left behind: " << rel;
    }
  }
};

// ---- row: a sphere at 9e307 (and a translate to -1e308) crashed the BVH builder.

TEST_F(BadInput, HugeCoordinatesAreRefusedWithTheShapeLine) {
  expect_error(rays("shapes:\n  - teapot: {}\n  - sphere: {center: [0, 0, 9e307], radius: 1}\n"),
               "s\\.yaml:3: sphere: coordinates beyond \\+-1e\\+300");
  expect_only({"s.yaml", "r.csv"});
  expect_error(rays("shapes:\n  - teapot: {}\n  - sphere:\n      center: [0, 0, 0]\n"
                    "      radius: 1\n      transform: {translate: [-1e308, 0, 0]}\n"),
               "s\\.yaml:3: sphere: coordinates beyond");
  write("huge.yaml", "shapes:\n  - teapot: {}\n  - sphere: {center: [0, 0, 9e307], radius: 1}\n"
                     "lights: [{point: {position: [0, 4, 4]}}]\n");
  expect_error(rbsim("run huge.yaml --no-html --no-progress --out out"),
               "huge\\.yaml:3: sphere: coordinates beyond");
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

// ---- row: aliases that expand an 86 KB file to a 4000 x 4000 net.

TEST_F(BadInput, AliasExpansionIsCappedBeforeAnythingIsBuilt) {
  std::string text = "p: &p [0, 0, 0, 1]\nr: &r [";
  for (int i = 0; i < 4000; ++i) text += i ? ", *p" : "*p";
  text += "]\nshapes:\n  - patch:\n      order: [2, 2]\n      knots_u: [0, 0, 1, 1]\n"
          "      knots_v: [0, 0, 1, 1]\n      points: [";
  for (int i = 0; i < 4000; ++i) text += i ? ", *r" : "*r";
  text += "]\n";
  // Not a settings group, not shapes: refused as an unknown key -- unless the expansion
  // check comes first, which it must (it runs on the document before any key is read).
  const Result r = rays(text);
  expect_error(r, "s\\.yaml:[0-9]+: the document with its aliases expanded \\(nodes so far\\) "
                  "\\([0-9]+\\) exceeds the YAML nodes limit of 5000000 \\(raise it with "
                  "RBSIM_MAX_YAML_NODES=N\\)");
  expect_only({"s.yaml", "r.csv"});
}

TEST_F(BadInput, ControlNetAboveThePatchLimitIsRefusedAtItsLine) {
  std::string text = "shapes:\n  - patch:\n      order: [2, 2]\n      knots_u: [0, 0";
  for (int i = 1; i < 11; ++i) text += ", " + std::to_string(i);
  text += ", 11, 11]\n      knots_v: [0, 0";
  for (int i = 1; i < 11; ++i) text += ", " + std::to_string(i);
  text += ", 11, 11]\n      points:\n";
  for (int i = 0; i < 12; ++i) {
    text += "        - [";
    for (int j = 0; j < 12; ++j) text += (j ? ", " : "") + std::string("[0, 0, 0, 1]");
    text += "]\n";
  }
  write("s.yaml", text);
  write("r.csv", kRays);
  expect_error(rbsim_env("RBSIM_MAX_PATCH_POINTS=100", "rays --scene s.yaml --rays r.csv --out o.csv"),
               "s\\.yaml:7: points: a 12 x 12 net \\(144\\) exceeds the control points per patch "
               "limit of 100");
  EXPECT_EQ(rbsim("rays --scene s.yaml --rays r.csv --out o.csv").code, 0);
}

TEST_F(BadInput, PatchesPerSceneAreCapped) {
  write("s.yaml", "shapes:\n  - teapot: {}\n  - teapot: {}\n  - teacup: {}\n");
  write("r.csv", kRays);
  expect_error(rbsim_env("RBSIM_MAX_SCENE_PATCHES=40", "rays --scene s.yaml --rays r.csv --out o.csv"),
               "s\\.yaml:3: teapot: the scene's patches with this shape \\(64\\) exceeds the "
               "patches per scene limit of 40");
  expect_only({"s.yaml", "r.csv"});
}

TEST_F(BadInput, MalformedLimitOverrideIsAnError) {
  write("s.yaml", kSphere);
  write("r.csv", kRays);
  expect_error(rbsim_env("RBSIM_MAX_INPUT_BYTES=lots", "rays --scene s.yaml --rays r.csv --out o.csv"),
               "RBSIM_MAX_INPUT_BYTES: expected a whole number >= 1, got 'lots'");
}

// ---- row: --scene /dev/zero read without limit.

TEST_F(BadInput, EndlessInputIsCutOffAtTheFileSizeLimit) {
  write("r.csv", kRays);
  expect_error(rbsim("rays --scene /dev/zero --rays r.csv --out o.csv"),
               "/dev/zero: bytes read so far \\([0-9]+\\) exceeds the input file size limit of "
               "268435456 \\(raise it with RBSIM_MAX_INPUT_BYTES=N\\)");
  write("big.csv", std::string(kRays) + std::string(2000, '\n'));
  write("s.yaml", kSphere);
  expect_error(rbsim_env("RBSIM_MAX_INPUT_BYTES=1000", "rays --scene s.yaml --rays big.csv --out o.csv"),
               "big\\.csv: its size in bytes \\(2048\\) exceeds the input file size limit of 1000");
  expect_only({"r.csv", "big.csv", "s.yaml"});
}

// ---- row: OBJ `deg 1000 1` and 300 001 Bezier breakpoints took 4 GB before the error.

TEST_F(BadInput, ObjDegreeAndBreakpointsAreCheckedBeforeTheKnotVector) {
  std::string parm = "parm u";
  for (int i = 0; i <= 300000; ++i) parm += " " + std::to_string(i);
  const std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\ncstype bezier\ndeg 1000 1\n"
                          "surf 0 300000 0 1 1 2 3 4\n" + parm + "\nend\n";
  write("m.obj", obj);
  expect_error(rays("shapes:\n  - obj: {file: m.obj}\n"),
               "m\\.obj:7: surf: degree 1000 x 1 above the maximum 15 \\(order 16\\)");
  write("m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\ncstype bezier\ndeg 15 1\n"
                 "surf 0 300000 0 1 1 2 3 4\n" + parm + "\nend\n");
  expect_error(rays("shapes:\n  - obj: {file: m.obj}\n"),
               "m\\.obj:8: parm u: control points along u \\(4500001\\) exceeds the control points "
               "per patch limit");
  expect_only({"s.yaml", "r.csv", "m.obj"});
}

// ---- row: off-chip memory sizes were allocations (3 GiB for 4 rays; 2^40 bad_alloc).

TEST_F(BadInput, OffchipMemorySizeIsAnAddressRangeNotAnAllocation) {
  write("s.yaml", kSphere);
  write("r.csv", kRays);
  for (const char* size : {"3221225472", "1099511627776"}) {
    write("a.yaml", std::string("offchip_memory: {size_bytes: ") + size + "}\n");
    const Result r = rbsim("rays --scene s.yaml --rays r.csv --out o.csv --force --model lt "
                           "--arch a.yaml");
    EXPECT_EQ(r.code, 0) << size << ": " << r.err;
    EXPECT_TRUE(fs::exists(dir_ / "o.csv"));
  }
  write("run.yaml", std::string(kTinyRun) + "arch: a.yaml\n");
  const Result r = rbsim("run run.yaml --set render.model=lt --no-html --no-progress --out out");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "out" / "frame.exr"));
}

// ---- row: camera.width/height 16384 (the allowed maximum) ended in bad_alloc.

TEST_F(BadInput, FramePixelsAreCappedBeforeTheFrameExists) {
  write("run.yaml", kTinyRun);
  expect_error(rbsim("run run.yaml --set camera.width=16384 --set camera.height=16384 --no-html "
                     "--no-progress --out out"),
               "--set camera\\.height=16384: camera: a 16384 x 16384 frame \\(268435456\\) exceeds "
               "the frame pixels limit of 16777216");
  std::string text = kTinyRun;
  text.replace(text.find("width: 16, height: 16"), 21, "width: 16384, height: 16384");
  write("big.yaml", text);
  expect_error(rbsim("run big.yaml --no-html --no-progress --out out"),
               "big\\.yaml:5: camera: a 16384 x 16384 frame");
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

// ---- row: a folder where a file is expected was read as an empty file.

TEST_F(BadInput, FolderGivenAsAFileIsRefused) {
  fs::create_directory(dir_ / "sub");
  write("run.yaml", std::string(kTinyRun) + "include: [sub]\n");
  expect_error(rbsim("run run.yaml --no-html --no-progress --out out"),
               "run\\.yaml:7: include: is a folder, not a file");
  write("run.yaml", kTinyRun);
  fs::create_directory(dir_ / "ad");
  // (The golden model stores --arch without reading it; the chip reads it.)
  expect_error(rbsim("run run.yaml --arch ad/ --set render.model=lt --no-html --no-progress --out out"),
               ".*ad/?: is a folder, not a file");
  write("r.csv", kRays);
  expect_error(rbsim("rays --scene sub --rays r.csv --out o.csv"), "sub: is a folder, not a file");
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  EXPECT_FALSE(fs::exists(dir_ / "o.csv"));
}

// Found by fuzz_run_config: an include name the system refuses (a component over 255
// bytes) escaped as a filesystem exception (fuzz/run_config/corpus/crash-include-name-*).
TEST_F(BadInput, IncludeNameTheSystemRefusesIsALineError) {
  write("run.yaml", std::string(kTinyRun) + "include: [" + std::string(300, 'x') + "]\n");
  expect_error(rbsim("run run.yaml --no-html --no-progress --out out"),
               "run\\.yaml:7: include: .*File name too long");
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

// ---- CAD files that are not what their name says: garbage, a real STEP file cut short,
// an empty file, a STEP file with no faces. Each is one error naming the file, through
// `rbsim run` and `rbsim rays`, and leaves no run folder or output (with or without
// OpenCASCADE in the build: without it the error says so, naming the file too).

TEST_F(BadInput, BrokenStepFilesAreOneErrorNamingTheFile) {
  const std::string real =
      slurp(fs::path(RBSIM_SOURCE_DIR) / "data/cad/nist_ftc_06_asme1_rd.stp");
  ASSERT_GT(real.size(), 4000u);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"garbage", "this is not a STEP file\n\x01\x02\x03"},
      {"truncated", real.substr(0, real.size() / 3)},
      {"empty", ""},
      {"no faces", "ISO-10303-21;\nHEADER;\nFILE_DESCRIPTION((''),'2;1');\n"
                   "FILE_NAME('','',(''),(''),'','','');\nFILE_SCHEMA(('AUTOMOTIVE_DESIGN'));\n"
                   "ENDSEC;\nDATA;\nENDSEC;\nEND-ISO-10303-21;\n"}};
  for (const auto& [what, text] : cases) {
    SCOPED_TRACE(what);
    // A cut file: the line where it ends (OpenCASCADE would read the part before the cut).
    const std::string where =
        what == "truncated"
            ? ":" + std::to_string(std::count(text.begin(), text.end(), '\n') + 1) +
                  ": the file ends without END-ISO-10303-21;: cut short\\?"
            : ": ";
    write("bad.step", text);
    expect_cad_refused("step", "bad.step", ".*bad\\.step" + where);
  }
}

// ---- row: damaged IGES read through OpenCASCADE, rendered from what survived, exit 0. The
// three damages of issue 23 made from a real B-rep file; each is one error at the first bad
// line, exit 2, nothing written (OpenCASCADE or not: both readers check the structure first).

TEST_F(BadInput, DamagedIgesIsRefusedAtItsFirstBadLine) {
  const std::string real = slurp(fs::path(RBSIM_SOURCE_DIR) / "data/cad/bearing.iges");
  std::vector<std::string> lines;
  for (std::size_t pos = 0; pos < real.size();) {
    const std::size_t end = real.find('\n', pos);
    lines.push_back(real.substr(pos, end - pos));
    pos = end + 1;
  }
  std::size_t d = 0, p = 0, t = 0;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    const char c = lines[k].size() > 72 ? lines[k][72] : ' ';
    if (c == 'D' && d == 0) d = k;
    if (c == 'P' && p == 0) p = k;
    if (c == 'T') t = k;
  }
  ASSERT_TRUE(d > 0 && p > d && t > p);
  auto text = [](const std::vector<std::string>& ls, std::size_t n) {
    std::string out;
    for (std::size_t k = 0; k < n; ++k) out += ls[k] + "\n";
    return out;
  };
  const std::size_t cut = p + 2 * (t - p) / 3;
  std::vector<std::string> x = lines, g = lines;
  x[d + 10][72] = 'X';
  g.insert(g.begin() + static_cast<long>(p + 100), lines[d - 1]);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {text(lines, cut), std::to_string(cut) + ": the file ends without the T \\(terminate\\)"},
      {text(x, x.size()), std::to_string(d + 11) + ": column 73: expected a section letter"},
      {text(g, g.size()), std::to_string(p + 101) + ": G line after the P section"}};
  for (const auto& [damaged, error] : cases) {
    SCOPED_TRACE(error);
    write("bad.igs", damaged);
    expect_cad_refused("iges", "bad.igs", ".*bad\\.igs:" + error);
  }
}

// ---- row: an arch file with a key twice used the first value.

TEST_F(BadInput, DuplicateArchKeyIsRefusedAtItsLine) {
  write("s.yaml", kSphere);
  write("r.csv", kRays);
  write("a.yaml", "clock_mhz: 10\nname: x\nclock_mhz: 20\n");
  expect_error(rbsim("rays --scene s.yaml --rays r.csv --out o.csv --model lt --arch a.yaml"),
               "a\\.yaml:3: duplicate key 'clock_mhz'");
  write("a.yaml", "path_stack:\n  onchip_entries: 8\n  onchip_entries: 9\n");
  expect_error(rbsim("rays --scene s.yaml --rays r.csv --out o.csv --model lt --arch a.yaml"),
               "a\\.yaml:3: duplicate key 'path_stack\\.onchip_entries'");
  expect_only({"s.yaml", "r.csv", "a.yaml"});
}

// ---- row: shared box / ray-box units other than 1, 2, 4 and a negative patch cache.

TEST_F(BadInput, SharedUnitsAndPatchCacheOutOfRangeAreLineErrors) {
  write("s.yaml", kSphere);
  write("r.csv", kRays);
  write("a.yaml", "name: x\nsubdivision:\n  box_units: 3\n");
  expect_error(rbsim("rays --scene s.yaml --rays r.csv --out o.csv --model lt --arch a.yaml"),
               "a\\.yaml:3: a subdivision unit of its own has 1, 2 or 4 .*: subdivision\\.box_units 3$");
  write("a.yaml", "subdivision: {ray_box_units: 3}\n");
  expect_error(rbsim("rays --scene s.yaml --rays r.csv --out o.csv --model at --arch a.yaml"),
               "a\\.yaml:1: a subdivision unit of its own has 1, 2 or 4 .*: subdivision\\.ray_box_units 3$");
  write("a.yaml", "host_interface:\n  patch_cache_entries: -1\n");
  expect_error(rbsim("rays --scene s.yaml --rays r.csv --out o.csv --model lt --arch a.yaml"),
               "a\\.yaml:2: host_interface\\.patch_cache_entries: -1 out of range \\[0, 64\\]");
  write("run.yaml", kTinyRun);
  expect_error(rbsim("run run.yaml --set render.model=lt --set arch.subdivision.box_units=3 "
                     "--no-html --no-progress --out out"),
               ".*a subdivision unit of its own has 1, 2 or 4 .*: subdivision\\.box_units 3$");
  // A pool sharing its units (issue 22): 0 units, more than 4P, a negative arbiter latency.
  const std::string shared = "subdivision:\n  structure: pool\n  pes: 2\n  unit_sharing: shared\n";
  write("a.yaml", shared + "  box_units: 0\n");
  expect_error(rbsim("rays --scene s.yaml --rays r.csv --out o.csv --model lt --arch a.yaml"),
               "a\\.yaml:5: subdivision\\.box_units: 0 out of range \\[1, 64\\]");
  write("a.yaml", shared + "  ray_box_units: 9\n");
  expect_error(rbsim("rays --scene s.yaml --rays r.csv --out o.csv --model at --arch a.yaml"),
               "a\\.yaml:5: a pool sharing its units has at most 4 x subdivision\\.pes \\(8\\): "
               "subdivision\\.ray_box_units 9$");
  write("a.yaml", shared + "  arbiter_latency: -2\n");
  expect_error(rbsim("rays --scene s.yaml --rays r.csv --out o.csv --model lt --arch a.yaml"),
               "a\\.yaml:5: subdivision\\.arbiter_latency: -2 out of range \\[0, 1000\\]");
  expect_error(rbsim("run run.yaml --set render.model=lt --set arch.subdivision.structure=pool "
                     "--set arch.subdivision.unit_sharing=shared --set arch.subdivision.box_units=17 "
                     "--no-html --no-progress --out out"),
               ".*a pool sharing its units has at most 4 x subdivision\\.pes \\(16\\): subdivision\\.box_units 17$");
  expect_only({"s.yaml", "r.csv", "a.yaml", "run.yaml"});
}

// ---- row: the tree's levels out of range, not a number, or misspelt (issue 22).

TEST_F(BadInput, TreeLevelsAreLineErrors) {
  write("s.yaml", kSphere);
  write("r.csv", kRays);
  write("a.yaml", "subdivision:\n  structure: tree\n  tree_levels: 0\n");
  expect_error(rbsim("rays --scene s.yaml --rays r.csv --out o.csv --model lt --arch a.yaml"),
               "a\\.yaml:3: subdivision\\.tree_levels: 0 out of range \\[1, 4\\]");
  write("a.yaml", "subdivision: {structure: tree, tree_levels: two}\n");
  expect_error(rbsim("rays --scene s.yaml --rays r.csv --out o.csv --model at --arch a.yaml"),
               "a\\.yaml:1: subdivision\\.tree_levels: .*");
  write("a.yaml", "subdivision:\n  structure: trees\n");
  expect_error(rbsim("rays --scene s.yaml --rays r.csv --out o.csv --model lt --arch a.yaml"),
               "a\\.yaml:2: subdivision\\.structure: 'trees' is not one of stages\\|tree\\|pool");
  write("run.yaml", kTinyRun);
  expect_error(rbsim("run run.yaml --set render.model=lt --set arch.subdivision.structure=tree "
                     "--set arch.subdivision.tree_levels=5 --no-html --no-progress --out out"),
               ".*subdivision\\.tree_levels: 5 out of range \\[1, 4\\]");
  expect_only({"s.yaml", "r.csv", "a.yaml", "run.yaml"});
}

// ---- row: --out naming a file the scene loads (m.obj) or the arch file was overwritten.

TEST_F(BadInput, OutputNeverReplacesAnInputEvenWithForce) {
  write("m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 1\ncstype bezier\ndeg 1 1\n"
                 "surf 0 1 0 1 1 2 3 4\nend\n");
  write("s.yaml", "shapes:\n  - obj: {file: m.obj}\n");
  write("r.csv", kRays);
  const std::string obj = slurp(dir_ / "m.obj");
  expect_error(rbsim("rays --scene s.yaml --rays r.csv --out m.obj --force"),
               ".*m\\.obj: output would overwrite the input file");
  EXPECT_EQ(slurp(dir_ / "m.obj"), obj);
  write("a.yaml", "clock_mhz: 10\n");
  expect_error(rbsim("rays --scene s.yaml --rays r.csv --out a.yaml --arch a.yaml --force"),
               "a\\.yaml: output would overwrite the input file");
  EXPECT_EQ(slurp(dir_ / "a.yaml"), "clock_mhz: 10\n");
  // A run folder holding the run's own config would be deleted by --force.
  fs::create_directory(dir_ / "out");
  write("out/run.yaml", kTinyRun);
  expect_error(rbsim("run out/run.yaml --no-html --no-progress --out out --force"),
               "out: the output folder holds the input file");
  EXPECT_EQ(slurp(dir_ / "out" / "run.yaml"), kTinyRun);
  expect_only({"s.yaml", "r.csv", "m.obj", "a.yaml", "out"});
}

// ---- row: --stats DIR replaced a user's DIR/stats.txt without --force.

TEST_F(BadInput, StatsFolderOfAUserIsNotOverwritten) {
  write("s.yaml", kSphere);
  write("r.csv", kRays);
  fs::create_directory(dir_ / "st");
  write("st/stats.txt", "my notes\n");
  expect_error(rbsim("rays --scene s.yaml --rays r.csv --out o.csv --model lt --stats st"),
               "--stats st: exists and is not an rbsim --stats folder; use --force");
  EXPECT_EQ(slurp(dir_ / "st" / "stats.txt"), "my notes\n");
  EXPECT_FALSE(fs::exists(dir_ / "o.csv"));
  // Its own earlier output is replaced without --force; a user's folder with --force.
  ASSERT_EQ(rbsim("rays --scene s.yaml --rays r.csv --out o.csv --model lt --stats st2").code, 0);
  EXPECT_EQ(rbsim("rays --scene s.yaml --rays r.csv --out o.csv --model lt --stats st2").code, 0);
  EXPECT_EQ(rbsim("rays --scene s.yaml --rays r.csv --out o.csv --model lt --stats st --force").code, 0);
  EXPECT_NE(slurp(dir_ / "st" / "stats.txt"), "my notes\n");
  expect_only({"s.yaml", "r.csv", "o.csv", "st", "st2"});
}

TEST_F(BadInput, ForceNeverTakesAUsersFolderWithIt) {
  write("run.yaml", kTinyRun);
  fs::create_directory(dir_ / "home");
  write("home/thesis.tex", "years of work\n");
  expect_error(rbsim("run run.yaml --no-html --no-progress --out home --force"),
               "home: exists and is not an rbsim run folder \\(no report\\.json\\)");
  write("s.yaml", kSphere);
  write("r.csv", kRays);
  expect_error(rbsim("rays --scene s.yaml --rays r.csv --out o.csv --model lt --stats home --force"),
               "--stats home: holds 'thesis\\.tex', which is not an rbsim --stats file");
  EXPECT_EQ(slurp(dir_ / "home" / "thesis.tex"), "years of work\n");
  expect_only({"run.yaml", "home", "s.yaml", "r.csv"});
}

// ---- row: camera errors had no line.

TEST_F(BadInput, CameraErrorsNameTheCameraLine) {
  std::string text = kTinyRun;
  text.replace(text.find("up: [0, 1, 0]"), 13, "up: [0, 0, 1]");
  write("c.yaml", text);
  expect_error(rbsim("run c.yaml --no-html --no-progress --out out"),
               "c\\.yaml:5: camera\\.up is parallel to the view direction");
  text = kTinyRun;
  text.replace(text.find("position: [0, 0, 5]"), 19, "position: [0, 0, 0]");
  write("c.yaml", text);
  expect_error(rbsim("run c.yaml --no-html --no-progress --out out"),
               "c\\.yaml:5: camera\\.look_at equals camera\\.position");
  write("c.yaml", kTinyRun);
  expect_error(rbsim("run c.yaml --set camera.up=0,0,1 --no-html --no-progress --out out"),
               "--set camera\\.up=0,0,1: camera\\.up is parallel");
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

// ---- row: --jobs 0 printed two parser lines without the prefix.

TEST_F(BadInput, CommandLineErrorsAreOnePrefixedLine) {
  expect_error(rbsim("run --jobs 0"), "--jobs: ");
  expect_error(rbsim("rays --model nonsense"), "--model: ");
  expect_error(rbsim("frobnicate"), ".+");
  EXPECT_EQ(rbsim("--help").code, 0);
}

// ---- row: --out below a regular file or in /proc gave a raw "filesystem error:" text.

TEST_F(BadInput, UnwritableOutputPlacesNameThePathAndReason) {
  write("s.yaml", kSphere);
  write("r.csv", kRays);
  write("file", "x");
  write("run.yaml", kTinyRun);
  for (const std::string& args :
       {std::string("rays --scene s.yaml --rays r.csv --out file/o.csv"),
        std::string("rays --scene s.yaml --rays r.csv --out /proc/rbsim-o.csv"),
        std::string("rays --scene s.yaml --rays r.csv --out o.csv --model lt --stats file/st"),
        std::string("run run.yaml --no-html --no-progress --out file/out"),
        std::string("run run.yaml --no-html --no-progress --out /proc/rbsim-out")}) {
    const Result r = rbsim(args);
    EXPECT_NE(r.code, 0) << args;
    const auto lines = lines_of(r.err);
    ASSERT_EQ(lines.size(), 1u) << args << "\n" << r.err;
    EXPECT_TRUE(std::regex_search(lines[0], std::regex("^rbsim: error: ([^ ]*/)?(file|/proc)[^ ]*: .+")))
        << args << "\n" << lines[0];
    EXPECT_EQ(lines[0].find("filesystem error"), std::string::npos) << lines[0];
  }
  expect_only({"s.yaml", "r.csv", "file", "run.yaml"});
}

// ---- second YAML documents, binary bytes in messages, one file mode for all outputs.

TEST_F(BadInput, SecondYamlDocumentIsAnError) {
  expect_error(rays(std::string(kSphere) + "---\nshapes: [{teapot: {}}]\n"),
               "s\\.yaml:4: a second YAML document");
  write("run.yaml", std::string(kTinyRun) + "---\ncamera: {width: 8}\n");
  expect_error(rbsim("run run.yaml --no-html --no-progress --out out"),
               "run\\.yaml:8: a second YAML document");
  write("s.yaml", kSphere);
  write("a.yaml", "clock_mhz: 10\n---\nclock_mhz: 20\n");
  expect_error(rbsim("rays --scene s.yaml --rays r.csv --out o.csv --model lt --arch a.yaml"),
               "a\\.yaml:3: a second YAML document");
}

TEST_F(BadInput, BinaryBytesAreEscapedInErrorLines) {
  write("s.yaml", kSphere);
  write("r.csv", std::string("ox,oy,oz,dx,dy,dz\n1,2,3,\x01\x02\xff\x1b[31m,0,1\n"));
  const Result r = rbsim("rays --scene s.yaml --rays r.csv --out o.csv");
  expect_error(r, "r\\.csv:2: column dx: expected a finite number, got '\\\\x01\\\\x02\\\\xff\\\\x1b\\[31m'");
  for (char c : r.err) {
    const auto u = static_cast<unsigned char>(c);
    EXPECT_TRUE(u == '\n' || (u >= 0x20 && u < 0x7f)) << static_cast<int>(u);
  }
}

TEST_F(BadInput, EveryOutputHasTheSameFileMode) {
  write("run.yaml", kTinyRun);
  ASSERT_EQ(rbsim("run run.yaml --no-progress --out out").code, 0);
  write("s.yaml", kSphere);
  write("r.csv", kRays);
  ASSERT_EQ(rbsim("rays --scene s.yaml --rays r.csv --out o.csv --model lt --stats st").code, 0);
  const mode_t mask = ::umask(0);
  ::umask(mask);
  const auto expected = static_cast<fs::perms>(0666 & ~mask);
  std::vector<fs::path> outputs = {dir_ / "o.csv"};
  for (const fs::path& d : {dir_ / "out", dir_ / "st"}) {
    EXPECT_EQ(fs::status(d).permissions(), static_cast<fs::perms>(0777 & ~mask)) << d;
    for (const auto& e : fs::directory_iterator(d)) outputs.push_back(e.path());
  }
  EXPECT_GE(outputs.size(), 9u);
  for (const fs::path& p : outputs) EXPECT_EQ(fs::status(p).permissions(), expected) << p;
}

// ---- rows: signals. A child run of rbsim that the test can signal, with its stderr.

class Signals : public BadInput {
 protected:
  pid_t spawn(const std::string& args) {
    const std::string cmd = "cd '" + dir_.string() + "' && exec '" + rbsim_cli_exe() + "' " +
                            args + " >/dev/null 2>'" + (dir_ / ".err").string() + "'";
    const char* argv[] = {"/bin/sh", "-c", cmd.c_str(), nullptr};
    pid_t pid = -1;
    EXPECT_EQ(posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ), 0);
    return pid;
  }
  static std::string rbsim_cli_exe() { return rbsim::cli_test::rbsim_exe(); }

  // Waits (up to a minute: a guard against a hang, not a speed check) until `pred` holds.
  template <class Pred>
  static bool wait_for(Pred pred) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::minutes(1);
    while (std::chrono::steady_clock::now() < end) {
      if (pred()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }

  void write_many_rays(int n) {
    std::string text = "ox,oy,oz,dx,dy,dz\n";
    for (int i = 0; i < n; ++i) {
      text += std::to_string((i % 300) / 100.0 - 1.5) + "," + std::to_string((i / 300 % 300) / 100.0 - 1.5) + ",5,0,0,-1\n";
    }
    write("r.csv", text);
  }
};

TEST_F(Signals, StopSignalsLeaveNoTemporaryOutput) {
  write("s.yaml", "shapes:\n  - teapot: {}\n");
  write_many_rays(100000);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    const pid_t pid = spawn("rays --scene s.yaml --rays r.csv --out o.csv");
    ASSERT_TRUE(wait_for([&] { return has_entry("o.csv.tmp-"); })) << "signal " << sig;
    ::kill(pid, sig);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << "signal " << sig;
    EXPECT_FALSE(has_entry(".tmp-")) << "signal " << sig;
    EXPECT_FALSE(fs::exists(dir_ / "o.csv"));
  }
}

TEST_F(Signals, KillLeavesARecognisableTemporaryTheNextRunRemoves) {
  write("s.yaml", "shapes:\n  - teapot: {}\n");
  write_many_rays(100000);
  const pid_t pid = spawn("rays --scene s.yaml --rays r.csv --out o.csv");
  ASSERT_TRUE(wait_for([&] { return has_entry("o.csv.tmp-"); }));
  ::kill(pid, SIGKILL);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(has_entry("o.csv.tmp-" + std::to_string(pid) + "-"));
  write_many_rays(10);
  ASSERT_EQ(rbsim("rays --scene s.yaml --rays r.csv --out o.csv").code, 0);
  EXPECT_FALSE(has_entry(".tmp-"));
  EXPECT_TRUE(fs::exists(dir_ / "o.csv"));
}

TEST_F(Signals, WorkersDieWithTheirParentAndTheNextRunSweepsItsFolder) {
  // The test becomes the workers' parent once rbsim dies (a subreaper), so it can see how
  // they ended: killed by the death signal, not by a normal exit tiles later. A worker
  // writing its tile at that moment may die of SIGPIPE first: the kernel closes a dying
  // process's files before it sends the children their death signal (do_exit:
  // exit_files, then exit_notify), so that is dying with the parent too.
  ASSERT_EQ(::prctl(PR_SET_CHILD_SUBREAPER, 1), 0);
  std::string text = kTinyRun;
  // Seconds of work for two workers (256x256 took 0.6 s: it could end before the kill).
  text.replace(text.find("width: 16, height: 16"), 21, "width: 1024, height: 1024");
  text.replace(text.find("model: golden"), 13, "model: lt, tile_size: 8");
  write("run.yaml", text);
  const pid_t pid = spawn("run run.yaml --jobs 2 --no-html --no-progress --out out");
  ASSERT_TRUE(wait_for([&] { return has_entry("out.tmp-"); }));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the workers are forked
  ::kill(pid, SIGKILL);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  int workers = 0;
  for (pid_t child; (child = ::waitpid(-1, &status, 0)) > 0;) {
    ++workers;
    EXPECT_TRUE(WIFSIGNALED(status) && (WTERMSIG(status) == SIGKILL || WTERMSIG(status) == SIGPIPE))
        << "worker " << child << " status " << status;
  }
  ::prctl(PR_SET_CHILD_SUBREAPER, 0);
  EXPECT_EQ(workers, 2);
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  EXPECT_TRUE(has_entry("out.tmp-" + std::to_string(pid) + "-"));
  write("run.yaml", kTinyRun);
  ASSERT_EQ(rbsim("run run.yaml --no-html --no-progress --out out").code, 0);
  EXPECT_FALSE(has_entry(".tmp-"));
  EXPECT_TRUE(fs::exists(dir_ / "out" / "frame.png"));
}

// ---- row: disk full during `run` left a half run folder. RLIMIT_FSIZE (with SIGXFSZ
// ignored, so write() fails with EFBIG) stands in for a full disk.

TEST_F(BadInput, FullDiskLeavesNoRunFolderAndKeepsTheOldOne) {
  write("run.yaml", kTinyRun);
  const Result r = rbsim_env("trap '' XFSZ; ulimit -f 2;", "run run.yaml --no-html --no-progress --out out");
  EXPECT_NE(r.code, 0);
  const auto lines = lines_of(r.err);
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_TRUE(std::regex_search(lines[0], std::regex("^rbsim: error: out/frame\\.exr: .*File too large")))
      << lines[0];
  expect_only({"run.yaml"});
  // With --force over an existing folder: the old folder stays as it was.
  ASSERT_EQ(rbsim("run run.yaml --no-html --no-progress --out out").code, 0);
  const std::string old_report = slurp(dir_ / "out" / "report.json");
  write("run.yaml", std::string(kTinyRun) + "intersect: {max_depth: 9}\n");
  EXPECT_NE(rbsim_env("trap '' XFSZ; ulimit -f 2;", "run run.yaml --no-html --no-progress --out out --force").code, 0);
  EXPECT_EQ(slurp(dir_ / "out" / "report.json"), old_report);
  EXPECT_FALSE(has_temporaries());
}

}  // namespace

// ---- row: render.sample (sampled frames) is strict: unknown keys and fractions outside
// (0, 1] are FILE:LINE errors, --sample out of range names the flag; nothing is written.

TEST_F(BadInput, SampleKeysAndFractionsAreCheckedAtTheirLine) {
  // kTinyRun without its render line (line 6): lines 6.. are the test's.
  std::string base = kTinyRun;
  base = base.substr(0, base.find("render:")) + "render:\n  model: golden\n";
  write("k.yaml", base + "  sample: {fraction: 0.5, seeed: 2}\n");
  expect_error(rbsim("run k.yaml --no-html --no-progress --out out"),
               "k\\.yaml:8: render\\.sample: unknown key 'seeed'");
  for (const char* bad : {"0", "-0.1", "1.5", "nan", "x"}) {
    write("f.yaml", base + "  sample:\n    fraction: " + std::string(bad) + "\n");
    expect_error(rbsim("run f.yaml --no-html --no-progress --out out"),
                 "f\\.yaml:9: render\\.sample\\.fraction: expected a fraction in \\(0, 1\\]");
  }
  write("s.yaml", base + "  sample: {fraction: 0.5, seed: -1}\n");
  expect_error(rbsim("run s.yaml --no-html --no-progress --out out"),
               "s\\.yaml:8: render\\.sample\\.seed: expected an integer");
  write("ok.yaml", base);
  for (const char* bad : {"0", "2", "1e-400", "abc"}) {
    expect_error(rbsim("run ok.yaml --sample " + std::string(bad) + " --no-html --no-progress --out out"),
                 "--sample: expected a fraction in \\(0, 1\\]");
  }
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}
