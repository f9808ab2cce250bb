#include "scene/trim.h"

#include <algorithm>
#include <utility>

namespace rbsim {

void Trim::add_loop(std::vector<glm::dvec2> loop) {
  if (loop.empty()) return;
  if (loop.front() != loop.back()) loop.push_back(loop.front());
  chains.push_back(std::move(loop));
}

void Trim::finish() {
  bool first = true;
  for (const auto& chain : chains) {
    for (const glm::dvec2& p : chain) {
      if (first) {
        lo = hi = p;
        first = false;
      }
      lo = glm::dvec2(std::min(lo.x, p.x), std::min(lo.y, p.y));
      hi = glm::dvec2(std::max(hi.x, p.x), std::max(hi.y, p.y));
    }
  }
}

bool Trim::contains(double u, double v) const {
  if (u < lo.x || u > hi.x || v < lo.y || v > hi.y) return false;
  bool inside = false;
  for (const auto& chain : chains) {
    for (std::size_t i = 1; i < chain.size(); ++i) {
      const glm::dvec2& a = chain[i - 1];
      const glm::dvec2& b = chain[i];
      // Half-open in v: a vertex on the test line is counted once, by one of its segments.
      if ((a.y > v) != (b.y > v)) {
        const double x = a.x + (v - a.y) * (b.x - a.x) / (b.y - a.y);
        if (u < x) inside = !inside;
      }
    }
  }
  return inside;
}

std::size_t Trim::points() const {
  std::size_t n = 0;
  for (const auto& chain : chains) n += chain.size();
  return n;
}

}  // namespace rbsim
