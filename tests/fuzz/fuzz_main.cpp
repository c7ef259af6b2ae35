// One harness of harnesses.hpp as a libFuzzer target: compiled once per harness with
// ROEOPT_FUZZ_HARNESS set to its name (CMakeLists.txt, ROEOPT_FUZZ).
#include "harnesses.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return roeopt::fuzz::ROEOPT_FUZZ_HARNESS(data, size);
}
