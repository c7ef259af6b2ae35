// Catch2's main, after the sweep-table reader's hook (io/sweep_table.hpp, read_table):
// read_table runs this program again as its reader.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include "io/sweep_table.hpp"

int main(int argc, char** argv) {
  if (const int code = roeopt::run_table_reader_if_asked(argc, argv); code >= 0) return code;
  return Catch::Session().run(argc, argv);
}
