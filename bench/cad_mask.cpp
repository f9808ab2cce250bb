// The primary-hit mask of a run config against OpenCASCADE ray casting of its CAD model
// (testbenches/geometry/cad_mask.h), at the config's full size:
//   cad_mask CONFIG.yaml MODEL.stp|.igs [--pixels RUN/pixels.bin] [--band N] [--depth D]
//            [--set KEY=VALUE ...]
// --pixels compares the mask of a finished `rbsim run` (its patch plane: an lt frame's own
// hits) instead of the golden query's. The model must be the config's only shape, without
// a transform (OCCT casts at the file's own coordinates). Prints one Markdown table row.
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "cad_mask.h"
#include "scene/input_error.h"

using namespace rbsim;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: cad_mask CONFIG.yaml MODEL [--pixels FILE] [--band N] "
                         "[--depth D] [--set KEY=VALUE ...]\n");
    return 2;
  }
  std::string pixels;
  int band = 1;
  double depth = 0.0;
  std::vector<std::string> sets;
  for (int i = 3; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--pixels") pixels = argv[i + 1];
    else if (a == "--band") band = std::atoi(argv[i + 1]);
    else if (a == "--depth") depth = std::atof(argv[i + 1]);
    else if (a == "--set") sets.push_back(argv[i + 1]);
    else {
      std::fprintf(stderr, "cad_mask: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  try {
    RunConfig config = load_run_config(argv[1], sets);
    ChipLimits limits;
    for (const std::string& s : config.arch_sets) {  // arch_set: {max_order, max_net}
      if (s.rfind("max_order=", 0) == 0) limits.max_order = std::stoi(s.substr(10));
      if (s.rfind("max_net=", 0) == 0) limits.max_net = std::stoi(s.substr(8));
    }
    fit_run_to_chip(config, limits);
    std::string name;
    int untransferred = 0;
    const TopoDS_Shape shape = read_brep_shape(argv[2], name, untransferred);
    if (depth <= 0.0) depth = 1e-4 * config.scene.bounds.diagonal();
    const cad_mask::Masks m = cad_mask::cast(config, shape);
    std::vector<std::uint8_t> run_mask;
    if (!pixels.empty()) {
      std::ifstream in(pixels, std::ios::binary);
      const std::size_t n = static_cast<std::size_t>(m.width) * m.height;
      std::vector<unsigned char> bytes(16 * n);
      if (!in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size())))
        throw InputError(pixels, "cannot read the frame's pixels.bin (wrong size for the config?)");
      run_mask.resize(n);
      for (std::size_t i = 0; i < n; ++i) {
        std::uint32_t bits = 0;
        for (int k = 0; k < 4; ++k) bits |= std::uint32_t(bytes[4 * (3 * n + i) + k]) << (8 * k);
        float patch = 0.0f;
        std::memcpy(&patch, &bits, 4);
        run_mask[i] = patch >= 0.0f ? 1 : 0;
      }
    }
    const cad_mask::Comparison c = cad_mask::compare(m, band, depth, pixels.empty() ? nullptr : &run_mask);
    std::printf("| %s | %dx%d | %s | %lld | %lld | %lld | %lld | %d | %lld |\n", argv[1], m.width,
                m.height, pixels.empty() ? "golden" : "pixels.bin",
                static_cast<long long>(c.hits_both), static_cast<long long>(c.mismatches),
                static_cast<long long>(c.mismatches_outside),
                static_cast<long long>(c.depth_outside), band,
                static_cast<long long>(c.pixels));
  } catch (const InputError& e) {
    std::fprintf(stderr, "rbsim: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
