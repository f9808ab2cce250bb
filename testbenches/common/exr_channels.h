// Every channel of an OpenEXR file as raw bytes by name (HALF channels 2 bytes a pixel,
// the others 4): what the frame tests compare bit for bit. Needs OpenEXR linked.
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>

namespace rbsim::cli_test {

inline std::map<std::string, std::string> exr_channels(const std::filesystem::path& path) {
  Imf::InputFile exr(path.string().c_str());
  const Imath::Box2i dw = exr.header().dataWindow();
  const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
  std::map<std::string, std::string> out;
  Imf::FrameBuffer fb;
  for (auto it = exr.header().channels().begin(); it != exr.header().channels().end(); ++it) {
    const std::size_t size = it.channel().type == Imf::HALF ? 2 : 4;
    std::string& bytes = out[it.name()];
    bytes.assign(size * static_cast<std::size_t>(w) * static_cast<std::size_t>(h), '\0');
    fb.insert(it.name(), Imf::Slice(it.channel().type, bytes.data(), size, size * static_cast<std::size_t>(w)));
  }
  exr.setFrameBuffer(fb);
  exr.readPixels(dw.min.y, dw.max.y);
  return out;
}

}  // namespace rbsim::cli_test
