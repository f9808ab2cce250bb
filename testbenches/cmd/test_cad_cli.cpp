// `rbsim rays` on CAD scene shapes, end to end: reader warnings reach stderr as one
// `rbsim: warning: FILE: ...` line each and the run succeeds; a malformed CAD file stops
// the run with one `rbsim: error: FILE:LINE: ...` line and exit code 2.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>

#include "cli_harness.h"

namespace {

namespace fs = std::filesystem;
using Result = rbsim::cli_test::CommandResult;
using rbsim::cli_test::slurp;

class CadCli : public rbsim::cli_test::CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    if (HasFatalFailure()) return;
    write("rays.csv", "ox,oy,oz,dx,dy,dz\n0,0,20,0,0,-1\n3,0,20,0,0,-1\n");
  }
};

TEST_F(CadCli, ExampleSceneRunsAndWarnsOneLineEach) {
  const std::string scene = std::string(RBSIM_SOURCE_DIR) + "/scenes/cad.yaml";
  const fs::path out = dir_ / "hits.csv";
  const Result r = rbsim("rays --scene '" + scene + "' --rays '" + (dir_ / "rays.csv").string() +
                         "' --out '" + out.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream lines(r.err);
  int warnings = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("rbsim: warning: ", 0) == 0) ++warnings;
  }
  // The cone's skipped entities, the bump's object name, the cylinder's g/vn statements
  // (its trim loops are read: no warning).
  EXPECT_EQ(warnings, 3) << r.err;
  // Both rays hit: the cone's apex region at the origin and the lens at x = 3.
  const std::string hits = slurp(out);
  EXPECT_NE(hits.find("\n1,"), std::string::npos) << hits;
  EXPECT_EQ(hits.find("\n0,"), std::string::npos) << hits;
}

TEST_F(CadCli, MalformedObjStopsWithFileLineError) {
  write("bad.obj", "v 0 0 0\ncstype bezier\ndeg 1 1\nsurf 0 1 0 1 1 1 1 9\nend\n");
  write("scene.yaml", "shapes:\n  - obj: {file: bad.obj}\n");
  const Result r = rbsim("rays --scene '" + (dir_ / "scene.yaml").string() + "' --rays '" +
                         (dir_ / "rays.csv").string() + "' --out '" + (dir_ / "o.csv").string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "rbsim: error: " + (dir_ / "bad.obj").string() +
                     ":4: surf: vertex index 9 out of range (the file has 1 vertices)\n");
  EXPECT_FALSE(fs::exists(dir_ / "o.csv"));
}

}  // namespace
