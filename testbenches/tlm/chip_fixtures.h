// Shared by the whole-chip testbenches (test_chip.cpp, test_at.cpp, test_sharing.cpp):
// the source dir, temp output folders, a pinhole ray grid and the bit-for-bit comparison with the golden scene query.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "scene/chip_fit.h"
#include "chip/chip_session.h"
#include "ray_grid.h"
#include "scene/query.h"

namespace rbsim::tlm::testing {

inline std::string source_dir() { return RBSIM_SOURCE_DIR; }

inline ArchParams arch(const std::string& name) {
  return load_arch_params(source_dir() + "/configs/arch/" + name + ".yaml");
}

// A run's output folder in the temp dir, one per test process.
inline std::filesystem::path temp_dir(const std::string& tag) {
  return std::filesystem::temp_directory_path() /
         ("rbsim_chip_" + tag + "_" + std::to_string(::getpid()));
}

inline nlohmann::json read_json(const std::filesystem::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

using rbsim::tlm::grid_rays;  // ray_grid.h, shared with bench/bench_chip

inline bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Runs `produce` in a forked child (SystemC elaborates once per process, so a second model
// needs its own process) and returns the text it produced; the child must exit 0 (an
// exception in it exits 3 rather than running the parent's remaining tests).
inline std::string text_from_child(const std::function<std::string()>& produce) {
  int fd[2];
  if (pipe(fd) != 0) {
    ADD_FAILURE() << "pipe failed";
    return {};
  }
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    std::string text;
    try {
      text = produce();
    } catch (...) {
      _exit(3);
    }
    std::size_t done = 0;
    while (done < text.size()) {
      const ssize_t n = write(fd[1], text.data() + done, text.size() - done);
      if (n <= 0) _exit(2);
      done += static_cast<std::size_t>(n);
    }
    _exit(0);
  }
  close(fd[1]);
  std::string text;
  char buf[4096];
  for (ssize_t n; (n = read(fd[0], buf, sizeof buf)) > 0;) text.append(buf, static_cast<std::size_t>(n));
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "child status " << status;
  return text;
}

// Returns the number of hits; every field must match the golden query.
// The patches are split to `limits` as run_chip splits them (the baseline's 5 x 5).
inline int expect_golden(const std::vector<RationalPatch>& patches, const std::vector<Ray>& rays,
                  const IntersectParams& params, const std::vector<TraceResult>& chip,
                  const ChipLimits& limits = {}) {
  Scene scene;
  scene.add_shape(ShapeKind::patch, patches);
  fit_scene_to_chip(scene, limits, "expect_golden");
  EXPECT_EQ(chip.size(), rays.size());
  int hits = 0;
  for (std::size_t i = 0; i < rays.size() && i < chip.size(); ++i) {
    SCOPED_TRACE("ray " + std::to_string(i));
    RayCounters counters;
    const SceneHit g = intersect_scene(scene, rays[i], params, counters);
    const TraceResult& c = chip[i];
    EXPECT_EQ(c.hit, g.hit);
    EXPECT_EQ(c.patch, g.patch);
    EXPECT_TRUE(same_bits(c.t, g.t)) << c.t << " vs " << g.t;
    EXPECT_TRUE(same_bits(c.u, g.u));
    EXPECT_TRUE(same_bits(c.v, g.v));
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(same_bits(c.normal[k], g.normal[k]));
    EXPECT_EQ(c.counters.nodes, counters.nodes);
    EXPECT_EQ(c.counters.leaves, counters.leaves);
    EXPECT_EQ(c.counters.box_tests, counters.box_tests);
    EXPECT_EQ(c.counters.bisections, counters.bisections);
    EXPECT_EQ(c.counters.resubdivisions, counters.resubdivisions);
    EXPECT_EQ(c.counters.cp_pushes, counters.cp_pushes);
    EXPECT_EQ(c.counters.path_pushes, counters.path_pushes);
    EXPECT_EQ(c.counters.path_pops, counters.path_pops);
    EXPECT_EQ(c.counters.cp_max_depth, counters.cp_max_depth);
    EXPECT_EQ(c.counters.patches_tested, counters.patches_tested);
    if (c.counters.patches_tested > 0) {
      EXPECT_GT(c.cycles, 0u);
    }
    hits += g.hit ? 1 : 0;
  }
  return hits;
}

}  // namespace rbsim::tlm::testing
