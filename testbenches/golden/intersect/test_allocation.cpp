// The hot path must not touch the heap once a thread's workspace has grown (intersect.cpp
// keeps stacks and Quad buffers in thread_local storage that keeps its capacity). Global
// operator new is replaced in this executable to count allocations.
#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include <gtest/gtest.h>

#include "golden/intersect.h"
#include "ray_sampling.h"
#include "golden/shapes.h"
#include "golden/teaset.h"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// malloc/free on both sides; GCC's -Wmismatched-new-delete cannot see the pairing.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace rbsim {
namespace {

long allocations_of_pass(const std::vector<RationalPatch>& patches,
                         const std::vector<Ray>& rays, const IntersectParams& params) {
  const long before = g_allocations.load();
  RayCounters c;
  long hits = 0;
  for (const Ray& ray : rays) {
    for (const RationalPatch& p : patches) hits += intersect_patch(p, ray, params, c).hit;
  }
  EXPECT_GT(hits, 0);
  return g_allocations.load() - before;
}

TEST(IntersectAllocation, SteadyStateAllocatesNothing) {
  for (const auto& patches : {teapot(), make_sphere(Vec3(0.0), 1.0)}) {
    testing::RaySampler sampler(testing::box_of_all(patches), 21);
    std::vector<Ray> rays;
    for (int i = 0; i < 200; ++i) rays.push_back(sampler.next());
    for (Traversal algorithm : {Traversal::recursive, Traversal::staged}) {
      for (LeafEstimate leaf : {LeafEstimate::box, LeafEstimate::newton}) {
        IntersectParams params;
        params.max_depth = 12;
        params.path_length = 3;
        params.algorithm = algorithm;
        params.leaf = leaf;
        allocations_of_pass(patches, rays, params);  // grows the workspace
        EXPECT_EQ(allocations_of_pass(patches, rays, params), 0)
            << "algorithm " << static_cast<int>(algorithm) << " leaf " << static_cast<int>(leaf);
      }
    }
  }
}

}  // namespace
}  // namespace rbsim
