#include <cstdlib>

#include "fuzz_common.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  setenv("RBSIM_MAX_INPUT_BYTES", "1048576", 1);
  setenv("RBSIM_MAX_YAML_NODES", "200000", 1);
  setenv("RBSIM_MAX_PATCH_POINTS", "4096", 1);
  setenv("RBSIM_MAX_SCENE_PATCHES", "4096", 1);
  setenv("RBSIM_MAX_FRAME_PIXELS", "65536", 1);
  return 0;
}
