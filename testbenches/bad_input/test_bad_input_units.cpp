// Hostile input in process: the limits table docs/usage/limits.md states, the YAML reader's
// expansion cap and one-document rule, message escaping, whole-or-nothing output folders
// and their stale temporaries, and the scene build's robustness (huge extents; growth
// with the number of shapes, measured in bytes allocated, not in time).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cfloat>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <new>
#include <numeric>
#include <regex>
#include <string>
#include <vector>

#include "problem_of.h"
#include "scene/bvh.h"
#include "scene/input_error.h"
#include "scene/resource_limits.h"
#include "scene/output_file.h"
#include "scene/scene.h"
#include "temp_folder.h"
#include "scene/yaml_input.h"

// Bytes allocated while g_counting is set: the scene build's growth without a clock.
namespace {
std::atomic<bool> g_counting{false};
std::atomic<std::uint64_t> g_allocated{0};
}  // namespace

// GCC flags free() on memory from operator new, which is malloc's here.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpragmas"
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocated += n;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace {

namespace fs = std::filesystem;
using rbsim::InputError;

using rbsim::bad_input::problem_of;

// An environment variable set for one scope.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) { setenv(name, value, 1); }
  ~ScopedEnv() { unsetenv(name_); }

 private:
  const char* name_;
};

TEST(Limits, DocsTableIsTheLimitTable) {
  const std::string doc =
      rbsim::cli_test::slurp(std::string(RBSIM_SOURCE_DIR) + "/docs/usage/limits.md");
  const std::string begin = "<!-- limits table: rbsim::limits_markdown() -->\n";
  const std::size_t at = doc.find(begin);
  ASSERT_NE(at, std::string::npos) << "docs/usage/limits.md has no limits table marker";
  const std::string table = rbsim::limits_markdown();
  EXPECT_EQ(doc.substr(at + begin.size(), table.size()), table)
      << "docs/usage/limits.md's limits table differs; it should read:\n" << table;
}

TEST(Limits, EnvironmentOverridesAndRejectsNonsense) {
  EXPECT_EQ(rbsim::limit(rbsim::LimitId::patch_points), 1000000u);
  {
    const ScopedEnv env("RBSIM_MAX_PATCH_POINTS", "17");
    EXPECT_EQ(rbsim::limit(rbsim::LimitId::patch_points), 17u);
  }
  for (const char* bad : {"0", "-5", "1e6", "12x", " 3"}) {
    const ScopedEnv env("RBSIM_MAX_PATCH_POINTS", bad);
    EXPECT_EQ(problem_of([] { rbsim::limit(rbsim::LimitId::patch_points); }).rfind(
                  "RBSIM_MAX_PATCH_POINTS: expected a whole number >= 1", 0),
              0u)
        << bad;
  }
}

TEST(YamlInput, AliasesCountOncePerUse) {
  const ScopedEnv env("RBSIM_MAX_YAML_NODES", "100");
  // 1 + 10 x (1 + 10) nodes: 111 > 100, from a file of 60 bytes.
  const std::string text = "- &a [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\n- [*a, *a, *a, *a, *a, *a, *a, *a, *a]\n";
  EXPECT_TRUE(std::regex_search(problem_of([&] { rbsim::load_yaml(text, "x.yaml"); }),
                                std::regex("^x\\.yaml:[12]: .*exceeds the YAML nodes limit of 100")));
  const ScopedEnv more("RBSIM_MAX_YAML_NODES", "200");
  EXPECT_EQ(rbsim::load_yaml(text, "x.yaml").size(), 2u);
}

// The expansion count (from the parser's events) equals a walk over the loaded nodes that
// visits an alias's node once per use, as every reader does: the limit is exact.
TEST(YamlInput, ExpansionCountEqualsAWalkOfTheLoadedNodes) {
  const auto walk = [](const YAML::Node& root) {
    std::uint64_t count = 0;
    std::vector<YAML::Node> todo{root};
    while (!todo.empty()) {
      const YAML::Node node = todo.back();
      todo.pop_back();
      ++count;
      if (node.IsSequence()) {
        for (const auto& item : node) todo.push_back(item);
      } else if (node.IsMap()) {
        for (const auto& kv : node) {
          todo.push_back(kv.first);
          todo.push_back(kv.second);
        }
      }
    }
    return count;
  };
  const std::vector<std::string> documents = {
      "a: 1\n",
      "- &a [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\n- [*a, *a, *a, *a, *a, *a, *a, *a, *a]\n",
      "a: &a {x: [1, 2], y: ~}\nb: &b [*a, *a, {k: *a}]\nc: [*b, *b, *a]\nd: *b\n",
      "- &s scalar\n- *s\n- {*s : *s}\n- &e\n- *e\n",
      "a: &a [1]\nb: &a [2, 3]\nc: *a\n",  // a redefined anchor: its latest node
      "x: &x {p: &p [0, 0, 0, 1], q: [*p, *p]}\ny: [*x, *x, [*x, [*x]]]\n",
  };
  for (const std::string& text : documents) {
    const std::uint64_t nodes = walk(YAML::Load(text));
    const std::string all = std::to_string(nodes), one_less = std::to_string(nodes - 1);
    const ScopedEnv exact("RBSIM_MAX_YAML_NODES", all.c_str());
    EXPECT_NO_THROW(rbsim::load_yaml(text, "x.yaml")) << text;
    const ScopedEnv fewer("RBSIM_MAX_YAML_NODES", one_less.c_str());
    EXPECT_NE(problem_of([&] { rbsim::load_yaml(text, "x.yaml"); })
                  .find("exceeds the YAML nodes limit of " + one_less),
              std::string::npos)
        << text << " (" << nodes << " nodes)";
  }
  // A bomb of 9 levels, each 10 aliases of the one before (10^9 nodes, 511 bytes), is
  // refused at the default limit with the line where the count passed it.
  std::string bomb = "l0: &l0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i < 9; ++i) {
    bomb += fmt::format("l{}: &l{} [", i, i);
    for (int k = 0; k < 10; ++k) bomb += fmt::format("{}*l{}", k ? ", " : "", i - 1);
    bomb += "]\n";
  }
  EXPECT_TRUE(std::regex_search(problem_of([&] { rbsim::load_yaml(bomb, "b.yaml"); }),
                                std::regex("^b\\.yaml:7: the document with its aliases expanded "
                                           "\\(nodes so far\\) \\([0-9]+\\) exceeds the YAML nodes "
                                           "limit of 5000000")));
}

// yaml-cpp loads an alias inside its own anchor's node as a cycle: an endless expansion.
TEST(YamlInput, AnAliasInsideItsOwnNodeIsAnError) {
  EXPECT_EQ(problem_of([] { rbsim::load_yaml("a: 1\nb: &x [1, [2, *x]]\n", "x.yaml"); }),
            "x.yaml:2: an alias inside the node its anchor names: the document never ends when "
            "its aliases are expanded");
}

TEST(YamlInput, OneDocumentPerFile) {
  EXPECT_EQ(problem_of([] { rbsim::load_yaml("a: 1\n---\nb: 2\n", "x.yaml"); }),
            "x.yaml:3: a second YAML document: a file holds one (remove the '---' line)");
  EXPECT_TRUE(rbsim::load_yaml("", "x.yaml").IsNull());
  EXPECT_EQ(rbsim::load_yaml("---\na: 1\n...\n", "x.yaml")["a"].as<int>(), 1);
  EXPECT_EQ(problem_of([] { rbsim::load_yaml("a: [1,\n", "x.yaml"); }).rfind("x.yaml:", 0), 0u);
  // yaml-cpp 0.7's LoadAll never returns on this (fuzz/scene/corpus/hang-loadall-*).
  EXPECT_TRUE(rbsim::load_yaml(",# 1~]\ns", "x.yaml").IsNull());
}

TEST(InputErrors, ControlAndNonUtf8BytesAreEscaped) {
  EXPECT_EQ(rbsim::printable("a\x01" "b\xff" "c\x1b[0m\n"), "a\\x01b\\xffc\\x1b[0m\\x0a");
  EXPECT_EQ(rbsim::printable("caf\xc3\xa9 \xe2\x82\xac"), "caf\xc3\xa9 \xe2\x82\xac");  // UTF-8 kept
  EXPECT_EQ(rbsim::printable("\xc0\xaf"), "\\xc0\\xaf");  // overlong '/'
  EXPECT_EQ(std::string(InputError("f\x07", "bad \x7f").what()), "f\\x07: bad \\x7f");
}

class Files : public rbsim::cli_test::TempFolderTest {};

TEST_F(Files, ReadingRefusesFoldersAndFilesAboveTheLimit) {
  fs::create_directory(dir_ / "d");
  EXPECT_EQ(problem_of([&] { rbsim::read_text_file((dir_ / "d").string()); }),
            (dir_ / "d").string() + ": is a folder, not a file");
  const std::string f = write("f", std::string(100, 'x'));
  const ScopedEnv env("RBSIM_MAX_INPUT_BYTES", "99");
  EXPECT_EQ(problem_of([&] { rbsim::read_text_file(f); }),
            f + ": its size in bytes (100) exceeds the input file size limit of 99 (raise it "
                "with RBSIM_MAX_INPUT_BYTES=N)");
  const ScopedEnv enough("RBSIM_MAX_INPUT_BYTES", "100");
  EXPECT_EQ(rbsim::read_text_file(f).size(), 100u);
}

TEST_F(Files, AFileReadAsInputIsNeverAnOutput) {
  const std::string f = write("in.txt", "x\n");
  (void)rbsim::read_text_file(f);
  EXPECT_TRUE(std::regex_search(
      problem_of([&] { rbsim::check_output_path(f, {}, "x", true); }),
      std::regex("output would overwrite the input file")));
  EXPECT_TRUE(std::regex_search(problem_of([&] { rbsim::check_output_folder(dir_.string()); }),
                                std::regex("holds the input file")));
}

TEST_F(Files, OutputFolderIsWholeOrNothing) {
  const std::string target = (dir_ / "run").string();
  {
    rbsim::OutputFolder folder(target);
    std::ofstream(fs::path(folder.path()) / "a") << "1";
    EXPECT_FALSE(fs::exists(target));  // nothing visible until commit
  }
  EXPECT_FALSE(fs::exists(target));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 0);
  {
    rbsim::OutputFolder folder(target);
    std::ofstream(fs::path(folder.path()) / "a") << "1";
    folder.commit();
  }
  {
    rbsim::OutputFolder folder(target);
    std::ofstream(fs::path(folder.path()) / "b") << "2";
    folder.commit();  // replaces the old folder as a whole
  }
  EXPECT_FALSE(fs::exists(fs::path(target) / "a"));
  EXPECT_TRUE(fs::exists(fs::path(target) / "b"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(Files, StaleTemporariesOfDeadProcessesAreRemovedLiveOnesKept) {
  // A pid that is certainly dead: a child that has exited and been reaped.
  const pid_t dead = fork();
  if (dead == 0) _exit(0);
  ASSERT_GT(dead, 0);
  int status = 0;
  ASSERT_EQ(waitpid(dead, &status, 0), dead);
  const std::string target = (dir_ / "o.csv").string();
  const std::string stale = target + ".tmp-" + std::to_string(dead) + "-abcdef";
  const std::string stale_dir = target + ".old-" + std::to_string(dead) + "-ghijkl";
  const std::string live = target + ".tmp-" + std::to_string(getpid()) + "-mnopqr";
  const std::string other = (dir_ / "o.csv2.tmp-").string() + std::to_string(dead) + "-stuvwx";
  for (const std::string& f : {stale, live, other}) write(fs::path(f).filename().string(), "x");
  fs::create_directory(stale_dir);
  write(fs::path(stale_dir).filename().string() + "/f", "x");
  rbsim::remove_stale_temporaries(target);
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_FALSE(fs::exists(stale_dir));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(other));  // another output's name
}

// ---- rows 1 and 2 of the issue: the host BVH (a box near DBL_MAX or of infinite extent
// crashed the builder; a rebuild after every shape made loading quadratic).

TEST(SceneBuild, BvhSurvivesHugeAndOverflowingExtents) {
  std::vector<rbsim::Box> boxes;
  for (int i = 0; i < 40; ++i) {
    const double x = i;
    boxes.push_back({rbsim::Vec3(x, 0, 0), rbsim::Vec3(x + 1, 1, 1)});
  }
  boxes.push_back({rbsim::Vec3(0, 0, 9e307 - 1), rbsim::Vec3(1, 1, 9e307 + 1)});
  boxes.push_back({rbsim::Vec3(-DBL_MAX, 0, 0), rbsim::Vec3(DBL_MAX, 1, 1)});  // extent: inf
  boxes.push_back({rbsim::Vec3(-1e308, -1e308, -1e308), rbsim::Vec3(-1e308, -1e308, -1e308)});
  const rbsim::Bvh bvh = rbsim::build_bvh(boxes);
  std::vector<int> items = bvh.items;
  std::sort(items.begin(), items.end());
  std::vector<int> all(boxes.size());
  std::iota(all.begin(), all.end(), 0);
  EXPECT_EQ(items, all);  // every box in exactly one leaf
}

// The bytes allocated to load a scene of n teapots and answer one query (a lazy build
// happens there): rebuilding the BVH after every shape makes it grow like n^2.
std::uint64_t bytes_to_load_teapots(int n) {
  std::string text = "shapes:\n";
  for (int i = 0; i < n; ++i) {
    text += "  - teapot: {transform: {translate: [" + std::to_string(4 * (i % 50)) + ", " +
            std::to_string(4 * (i / 50)) + ", 0]}}\n";
  }
  g_allocated = 0;
  g_counting = true;
  const rbsim::Scene scene = rbsim::parse_scene(text, "teapots.yaml");
  rbsim::RayCounters counters;
  rbsim::Ray ray;
  ray.origin = rbsim::Vec3(1, 1, 10);
  ray.direction = rbsim::Vec3(0, 0, -1);
  (void)rbsim::intersect_scene(scene, ray, rbsim::IntersectParams{}, counters);
  g_counting = false;
  return g_allocated.load();
}

TEST(SceneBuild, LoadingGrowsLinearlyInTheNumberOfShapes) {
  const double ratio = static_cast<double>(bytes_to_load_teapots(500)) /
                       static_cast<double>(bytes_to_load_teapots(250));
  // Linear (or n log n): about 2; one BVH build per shape: about 4.
  EXPECT_LT(ratio, 2.6) << "doubling the shapes multiplied the bytes allocated by " << ratio;
}

}  // namespace
