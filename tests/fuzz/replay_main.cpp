// Replays the committed seed corpora and crash regressions through the harnesses, in
// any build (ctest: fuzz_regressions): tests/fuzz/{corpus,regressions}/<harness>/*.
// A harness that finds something aborts, naming the file on stderr first.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "harnesses.hpp"
#include "io/sweep_table.hpp"

int main(int argc, char** argv) {
  // read_table (the table harness's merge) runs this program again as its reader.
  if (const int code = roeopt::run_table_reader_if_asked(argc, argv); code >= 0) return code;
  namespace fs = std::filesystem;
  using harness = int (*)(const std::uint8_t*, std::size_t);
  const std::map<std::string, harness> harnesses = {{"case_config", roeopt::fuzz::case_config},
                                                    {"sweep_config", roeopt::fuzz::sweep_config},
                                                    {"set_path", roeopt::fuzz::set_path},
                                                    {"journal", roeopt::fuzz::journal},
                                                    {"table", roeopt::fuzz::table}};
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s TESTS_FUZZ_DIRECTORY\n", argv[0]);
    return 2;
  }
  const fs::path root = argv[1];
  int regressions = 0, seeds = 0;
  for (const auto& [name, run] : harnesses) {
    for (const char* kind : {"regressions", "corpus"}) {
      const fs::path directory = root / kind / name;
      if (!fs::is_directory(directory)) continue;
      std::vector<fs::path> files;
      for (const auto& entry : fs::directory_iterator(directory))
        if (entry.is_regular_file() && entry.path().filename() != "README.md") files.push_back(entry.path());
      std::sort(files.begin(), files.end());
      for (const auto& file : files) {
        std::ifstream in(file, std::ios::binary);
        std::ostringstream bytes;
        bytes << in.rdbuf();
        const std::string input = bytes.str();
        std::fprintf(stderr, "%s %s\n", name.c_str(), file.c_str());
        run(reinterpret_cast<const std::uint8_t*>(input.data()), input.size());
        ++(std::string(kind) == "regressions" ? regressions : seeds);
      }
    }
  }
  std::printf("replayed %d regression inputs and %d seeds through %zu harnesses\n", regressions, seeds,
              harnesses.size());
  return seeds > 0 ? 0 : 1;
}
