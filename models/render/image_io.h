// Frame outputs: frame.exr with half RGB and the AOV channels, and a
// tone-mapped frame.png. Each file is written to a temporary file in the same folder and
// renamed over the target, so no run ever leaves a truncated file.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "render/renderer.h"

namespace rbsim {

// The channels of frame.exr, declared once (write_exr writes these): R G B (half, the
// linear radiance), Z N.x N.y N.z patch u v (float), cycles nodes stack_depth (uint), each
// a field of PixelSample. Misses: Z = +inf, patch = -1.
enum class ExrPixel { half, float32, uint32 };
struct ExrChannel {
  const char* name;
  ExrPixel type;
  std::size_t offset;  // of its PixelSample field (a float for a half channel)
};
const std::vector<ExrChannel>& exr_channels();

// threads > 1: line blocks are compressed on that many of OpenEXR's worker threads (the
// same file, byte for byte; it is written in line order either way).
void write_exr(const std::string& path, const Frame& frame, int threads = 1);
// Clamp to [0, 1], sRGB transfer curve, 8-bit RGB.
void write_png(const std::string& path, const Frame& frame);
// pixels.bin: the per-pixel cost AOVs for tools/report/make_report.py (numpy.fromfile
// reads it; OpenEXR bindings are not a Debian python3 package): four little-endian planes
// of width x height values, row-major from the top row: uint32 cycles, uint32 nodes,
// uint32 stack_depth, float32 patch (-1: a miss, or a pixel a partial frame never rendered).
void write_pixels_bin(const std::string& path, const Frame& frame);
const char* pixels_bin_layout();
// sRGB-encoded 8-bit value of a linear radiance (the PNG tone map).
unsigned char tone_map(float linear);

// Calls write(temp) with a fresh temporary path beside `path`, then renames it over
// `path`; on any exception the temporary is removed and the exception rethrown.
void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write);

}  // namespace rbsim
