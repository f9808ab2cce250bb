# Warnings and sanitizer flags as INTERFACE targets that every rbsim target links.
add_library(rbsim_warnings INTERFACE)
add_library(rbsim::warnings ALIAS rbsim_warnings)
target_compile_options(rbsim_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-align
  -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion)

add_library(rbsim_options INTERFACE)
add_library(rbsim::options ALIAS rbsim_options)
# Bit-identity between the golden and timed models needs one rounding per operation:
# no FMA contraction, no fast-math reassociation.
target_compile_options(rbsim_options INTERFACE -ffp-contract=off)
# Instruction scheduling and string-operation strategies for the build machine; the
# instruction set stays the baseline one, so results are the same bits on any x86-64.
# Generic tuning zero-fills the kernels' small work structs with `rep stos`, whose startup
# cost was ~10 % of an lt frame (perf; tools/bench-frame: lt 1.64 s -> 1.48 s, golden equal).
option(RBSIM_TUNE_NATIVE "tune code generation (-mtune=native) for the build machine" ON)
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-mtune=native RBSIM_HAVE_MTUNE_NATIVE)
if(RBSIM_TUNE_NATIVE AND RBSIM_HAVE_MTUNE_NATIVE)
  target_compile_options(rbsim_options INTERFACE -mtune=native)
endif()
if(RBSIM_FUZZ)
  # Coverage for libFuzzer in every library; the fuzzer's main is linked into fuzz_* only.
  target_compile_options(rbsim_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined
    -fno-omit-frame-pointer -fno-sanitize-recover=undefined -g)
  target_link_options(rbsim_options INTERFACE -fsanitize=address,undefined)
endif()
if(RBSIM_SANITIZE)
  target_compile_options(rbsim_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(rbsim_options INTERFACE -fsanitize=address,undefined)
endif()
