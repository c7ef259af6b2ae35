// One harness of harnesses.hpp as a libFuzzer target: compiled once per harness with
// ROEOPT_FUZZ_HARNESS set to its name (CMakeLists.txt, ROEOPT_FUZZ).
#include <cstdlib>

#include "harnesses.hpp"
#include "io/sweep_table.hpp"

// read_table (the table harness's merge) runs this program again as its sweep-table
// reader (io/sweep_table.hpp): libFuzzer calls this before it parses its arguments.
extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  if (const int code = roeopt::run_table_reader_if_asked(*argc, *argv); code >= 0) std::_Exit(code);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return roeopt::fuzz::ROEOPT_FUZZ_HARNESS(data, size);
}
