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

const std::vector<ExrChannel>& exr_channels() {
  static const std::vector<ExrChannel> channels = {
      {"R", ExrPixel::half, offsetof(PixelSample, r)},
      {"G", ExrPixel::half, offsetof(PixelSample, g)},
      {"B", ExrPixel::half, offsetof(PixelSample, b)},
      {"Z", ExrPixel::float32, offsetof(PixelSample, z)},
      {"N.x", ExrPixel::float32, offsetof(PixelSample, nx)},
      {"N.y", ExrPixel::float32, offsetof(PixelSample, ny)},
      {"N.z", ExrPixel::float32, offsetof(PixelSample, nz)},
      {"patch", ExrPixel::float32, offsetof(PixelSample, patch)},
      {"u", ExrPixel::float32, offsetof(PixelSample, u)},
      {"v", ExrPixel::float32, offsetof(PixelSample, v)},
      {"cycles", ExrPixel::uint32, offsetof(PixelSample, cycles)},
      {"nodes", ExrPixel::uint32, offsetof(PixelSample, nodes)},
      {"stack_depth", ExrPixel::uint32, offsetof(PixelSample, stack_depth)}};
  return channels;
}

void write_exr(const std::string& path, const Frame& frame, int threads) {
  const std::size_t n = frame.pixels.size();
  const std::vector<ExrChannel>& channels = exr_channels();
  // The half channels interleaved in one buffer, converted from their float fields.
  const auto halves = static_cast<std::size_t>(std::count_if(
      channels.begin(), channels.end(), [](const ExrChannel& c) { return c.type == ExrPixel::half; }));
  std::vector<half> half_pixels(halves * n);
  Imf::Header header(frame.width, frame.height);
  Imf::FrameBuffer fb;
  const std::size_t xs = sizeof(PixelSample);
  const std::size_t ys = xs * static_cast<std::size_t>(frame.width);
  auto* base = reinterpret_cast<char*>(const_cast<PixelSample*>(frame.pixels.data()));
  std::size_t half_index = 0;
  for (const ExrChannel& c : channels) {
    if (c.type == ExrPixel::half) {
      half* plane = half_pixels.data() + half_index++;
      for (std::size_t i = 0; i < n; ++i) {
        float value = 0.0f;
        std::memcpy(&value, base + i * xs + c.offset, sizeof value);
        plane[halves * i] = half(value);
      }
      header.channels().insert(c.name, Imf::Channel(Imf::HALF));
      fb.insert(c.name, Imf::Slice(Imf::HALF, reinterpret_cast<char*>(plane),
                                   halves * sizeof(half), halves * sizeof(half) * frame.width));
    } else {
      const Imf::PixelType type = c.type == ExrPixel::float32 ? Imf::FLOAT : Imf::UINT;
      header.channels().insert(c.name, Imf::Channel(type));
      fb.insert(c.name, Imf::Slice(type, base + c.offset, xs, ys));
    }
  }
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
