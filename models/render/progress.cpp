#include "render/progress.h"

#include <string>

#include <fmt/format.h>

namespace rbsim {

int rows_done(const Frame& frame) {
  int rows = 0;
  for (int y = 0; y < frame.height; ++y) {
    bool full = true;
    for (int x = 0; x < frame.width && full; ++x) {
      full = frame.done[static_cast<std::size_t>(y) * frame.width + x] != 0;
    }
    rows += full ? 1 : 0;
  }
  return rows;
}

Progress::Progress(std::FILE* out, bool interactive, double plain_every)
    : out_(out),
      interactive_(interactive),
      plain_every_(plain_every),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

std::string Progress::line(const Frame& frame, double elapsed) {
  const FrameStats& s = frame.stats;
  const std::int64_t rays = s.rays[0] + s.rays[1] + s.rays[2];
  const std::int64_t total = static_cast<std::int64_t>(frame.width) * frame.height;
  const double done = total > 0 ? static_cast<double>(s.pixels) / static_cast<double>(total) : 1.0;
  const double rate = elapsed > 0.0 ? static_cast<double>(rays) / elapsed : 0.0;
  const std::string eta =
      done > 0.0 ? fmt::format("{:.0f} s", elapsed * (1.0 - done) / done) : std::string("?");
  return fmt::format("rows {}/{}  tiles {}/{}  {:3.0f}%  {:.0f} rays/s  ETA {}", rows_done(frame),
                     frame.height, s.tiles, frame.tiles_total, 100.0 * done, rate, eta);
}

void Progress::update(const Frame& frame) {
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  if (since < (interactive_ ? 0.1 : plain_every_)) return;
  last_ = now;
  const std::string text = line(frame, std::chrono::duration<double>(now - start_).count());
  if (interactive_) {
    // \r and erase-to-end-of-line: the bar stays one line however its length changes.
    std::fprintf(out_, "\r%s\x1b[K", text.c_str());
    drawn_ = true;
  } else {
    std::fprintf(out_, "rbsim run: %s\n", text.c_str());
  }
  std::fflush(out_);
}

void Progress::finish() {
  if (interactive_ && drawn_) {
    std::fprintf(out_, "\r\x1b[K");
    std::fflush(out_);
  }
  drawn_ = false;
}

}  // namespace rbsim
