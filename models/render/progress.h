// Progress of a long run on stderr: on a terminal one line redrawn in
// place (rows done, rays per second, ETA); otherwise (a log, a CI job) one plain line every
// few seconds, so a log is readable and a short run writes nothing.
#pragma once

#include <chrono>
#include <cstdio>

#include "render/renderer.h"

namespace rbsim {

class Progress {
 public:
  // interactive: redraw in place (stderr is a terminal); plain_every: seconds between
  // plain lines otherwise.
  Progress(std::FILE* out, bool interactive, double plain_every = 5.0);
  // Called after every merged tile; draws at most every 0.1 s (terminal) or plain_every.
  void update(const Frame& frame);
  // Clears the in-place bar so later output starts on a clean line.
  void finish();

  // The status line: "rows R/H  tiles T/N  P%  X rays/s  ETA Ms" (no newline).
  static std::string line(const Frame& frame, double elapsed_seconds);

 private:
  std::FILE* out_;
  bool interactive_;
  double plain_every_;
  std::chrono::steady_clock::time_point start_, last_;
  bool drawn_ = false;
};

// Pixel rows of the frame whose every pixel has been rendered.
int rows_done(const Frame& frame);

}  // namespace rbsim
