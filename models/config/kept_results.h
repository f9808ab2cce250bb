// Results of a pure function of its text inputs, kept per key: `rbsim sweep` plans every
// point through the arch and tech parsers with the same few texts. Bounded (cleared when
// full) and safe to call from several threads; a failing computation keeps nothing, so
// its error is raised again on the next call.
#pragma once

#include <cstddef>
#include <mutex>
#include <string>
#include <unordered_map>
#include <utility>

namespace rbsim::tlm {

template <class T>
class KeptResults {
 public:
  explicit KeptResults(std::size_t max_entries) : max_entries_(max_entries) {}

  // The result kept for `key`, else make()'s, kept.
  template <class Make>
  T get(const std::string& key, Make&& make) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      const auto it = kept_.find(key);
      if (it != kept_.end()) return it->second;
    }
    T value = std::forward<Make>(make)();
    const std::lock_guard<std::mutex> lock(mutex_);
    if (kept_.size() >= max_entries_) kept_.clear();  // a bound, not a policy: sweeps reuse few
    kept_.emplace(key, value);
    return value;
  }

 private:
  const std::size_t max_entries_;
  std::mutex mutex_;
  std::unordered_map<std::string, T> kept_;
};

}  // namespace rbsim::tlm
