#include "render/image_io.h"

#include <algorithm>
#include <cerrno>
#include <cstddef>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <stdexcept>

#include "scene/output_file.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <ImfThreading.h>
#include <half.h>
#include <png.h>

namespace rbsim {

void write_atomically(const std::string& path,
                      const std::function<void(const std::string&)>& write) {
  // The temporary beside PATH (removed on failure and on a stop signal) that OpenEXR and
  // libpng write by name; the commit renames it over PATH.
  AtomicOutputFile out(path);
  const std::string temp = out.temp_path();
  try {
    write(temp);
    out.commit();
  } catch (const std::exception& e) {
    // "PATH: reason", naming the output rather than its temporary (OpenEXR and libpng
    // quote the file they were given).
    std::string reason = e.what();
    for (std::size_t at = reason.find(temp); at != std::string::npos; at = reason.find(temp))
      reason.replace(at, temp.size(), path);
    if (reason.rfind(path + ": ", 0) == 0) throw std::runtime_error(reason);
    throw std::runtime_error(path + ": " + reason);
  }
}

const std::vector<std::string>& exr_channel_names() {
  static const std::vector<std::string> names = {"R", "G", "B", "Z", "N.x", "N.y", "N.z",
                                                 "patch", "u", "v", "cycles", "nodes",
                                                 "stack_depth"};
  return names;
}

void write_exr(const std::string& path, const Frame& frame, int threads) {
  const std::size_t n = frame.pixels.size();
  std::vector<half> rgb(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    rgb[3 * i] = half(frame.pixels[i].r);
    rgb[3 * i + 1] = half(frame.pixels[i].g);
    rgb[3 * i + 2] = half(frame.pixels[i].b);
  }
  Imf::Header header(frame.width, frame.height);
  Imf::FrameBuffer fb;
  const std::size_t xs = sizeof(PixelSample);
  const std::size_t ys = xs * static_cast<std::size_t>(frame.width);
  auto* base = reinterpret_cast<char*>(const_cast<PixelSample*>(frame.pixels.data()));
  const char* rgb_names[] = {"R", "G", "B"};
  for (int c = 0; c < 3; ++c) {
    header.channels().insert(rgb_names[c], Imf::Channel(Imf::HALF));
    fb.insert(rgb_names[c], Imf::Slice(Imf::HALF, reinterpret_cast<char*>(rgb.data() + c),
                                       3 * sizeof(half), 3 * sizeof(half) * frame.width));
  }
  auto add = [&](const char* name, Imf::PixelType type, std::size_t offset) {
    header.channels().insert(name, Imf::Channel(type));
    fb.insert(name, Imf::Slice(type, base + offset, xs, ys));
  };
  add("Z", Imf::FLOAT, offsetof(PixelSample, z));
  add("N.x", Imf::FLOAT, offsetof(PixelSample, nx));
  add("N.y", Imf::FLOAT, offsetof(PixelSample, ny));
  add("N.z", Imf::FLOAT, offsetof(PixelSample, nz));
  add("patch", Imf::FLOAT, offsetof(PixelSample, patch));
  add("u", Imf::FLOAT, offsetof(PixelSample, u));
  add("v", Imf::FLOAT, offsetof(PixelSample, v));
  add("cycles", Imf::UINT, offsetof(PixelSample, cycles));
  add("nodes", Imf::UINT, offsetof(PixelSample, nodes));
  add("stack_depth", Imf::UINT, offsetof(PixelSample, stack_depth));
  write_atomically(path, [&](const std::string& temp) {
    if (threads > 1 && Imf::globalThreadCount() < threads) Imf::setGlobalThreadCount(threads);
    Imf::OutputFile file(temp.c_str(), header, threads > 1 ? threads : 0);
    file.setFrameBuffer(fb);
    file.writePixels(frame.height);
  });
}

const char* pixels_bin_layout() {
  return "little-endian planes of frame.width x frame.height, row-major from the top row: "
         "uint32 cycles, uint32 nodes, uint32 stack_depth, float32 patch";
}

void write_pixels_bin(const std::string& path, const Frame& frame) {
  static_assert(sizeof(float) == 4, "float32 plane");
  const std::size_t n = frame.pixels.size();
  std::vector<unsigned char> bytes(16 * n);
  // Explicit little-endian bytes: the file means the same on any host.
  const auto put = [&](std::size_t plane, std::size_t i, std::uint32_t v) {
    unsigned char* d = bytes.data() + 4 * (plane * n + i);
    for (int k = 0; k < 4; ++k) d[k] = static_cast<unsigned char>(v >> (8 * k));
  };
  for (std::size_t i = 0; i < n; ++i) {
    const PixelSample& p = frame.pixels[i];
    put(0, i, p.cycles);
    put(1, i, p.nodes);
    put(2, i, p.stack_depth);
    std::uint32_t patch_bits = 0;
    std::memcpy(&patch_bits, &p.patch, 4);
    put(3, i, patch_bits);
  }
  write_atomically(path, [&](const std::string& temp) {
    std::FILE* f = std::fopen(temp.c_str(), "wb");
    if (f == nullptr) throw std::runtime_error(temp + ": cannot write: " + std::strerror(errno));
    const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
    if (std::fclose(f) != 0 || !ok) throw std::runtime_error(temp + ": write failed");
  });
}

unsigned char tone_map(float linear) {
  const double x = std::clamp(static_cast<double>(linear), 0.0, 1.0);
  const double s = x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
  return static_cast<unsigned char>(std::lround(255.0 * s));
}

void write_png(const std::string& path, const Frame& frame) {
  std::vector<unsigned char> rgb(3 * frame.pixels.size());
  for (std::size_t i = 0; i < frame.pixels.size(); ++i) {
    rgb[3 * i] = tone_map(frame.pixels[i].r);
    rgb[3 * i + 1] = tone_map(frame.pixels[i].g);
    rgb[3 * i + 2] = tone_map(frame.pixels[i].b);
  }
  write_atomically(path, [&](const std::string& temp) {
    png_image image;
    std::memset(&image, 0, sizeof(image));
    image.version = PNG_IMAGE_VERSION;
    image.width = static_cast<png_uint_32>(frame.width);
    image.height = static_cast<png_uint_32>(frame.height);
    image.format = PNG_FORMAT_RGB;
    if (png_image_write_to_file(&image, temp.c_str(), 0, rgb.data(), 0, nullptr) == 0) {
      const std::string message = image.message;
      png_image_free(&image);
      throw std::runtime_error(temp + ": cannot write PNG: " + message);
    }
  });
}

}  // namespace rbsim
