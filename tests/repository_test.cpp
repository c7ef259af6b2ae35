// A self-contained repository (issue 13): everything the code and the docs cite lives
// inside it. Fails on a reference to a path outside the repository, and on a citation
// "model.md sec. N" whose section src/model.md does not have.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The repository's own text files: the README, CMake, CI, and the sources, configs,
// sweeps, scripts and tests (not the fuzz corpora, which are bytes, nor results/).
std::vector<fs::path> text_files(const fs::path& root) {
  std::vector<fs::path> out{root / "README.md", root / "CMakeLists.txt", root / ".ci" / "run"};
  for (const char* dir : {"src", "configs", "sweeps", "scripts", "tests"}) {
    if (!fs::exists(root / dir)) continue;
    for (const auto& entry : fs::recursive_directory_iterator(root / dir)) {
      if (!entry.is_regular_file()) continue;
      const std::string path = entry.path().string();
      if (path.find("/fuzz/corpus") != std::string::npos || path.find("/fuzz/regressions") != std::string::npos ||
          path.find("__pycache__") != std::string::npos)
        continue;
      const std::string ext = entry.path().extension().string();
      if (ext == ".cpp" || ext == ".hpp" || ext == ".in" || ext == ".md" || ext == ".py" || ext == ".sh" ||
          ext == ".yaml" || ext == ".txt" || ext.empty())
        out.push_back(entry.path());
    }
  }
  return out;
}

}  // namespace

TEST_CASE("no reference to a path outside the repository", "[unit][repository]") {
  const fs::path root = ROEOPT_SOURCE_DIR;
  // The design notes beside the checkout (shared/) are not part of a clone.
  const std::regex outside(R"((\.\./shared|shared/design|\.\./seed))");
  for (const auto& file : text_files(root)) {
    if (file.filename() == "repository_test.cpp") continue;  // this test names the patterns
    const std::string text = slurp(file);
    std::smatch m;
    INFO(file.string());
    CHECK_FALSE(std::regex_search(text, m, outside));
  }
}

TEST_CASE("every model.md section cited in the code and docs exists in src/model.md", "[unit][repository]") {
  const fs::path root = ROEOPT_SOURCE_DIR;
  REQUIRE(fs::exists(root / "src" / "model.md"));
  REQUIRE(fs::exists(root / "configs" / "thesis-cases.md"));
  std::set<int> sections;
  const std::regex heading(R"(\n## (\d+)\.)");
  const std::string model = slurp(root / "src" / "model.md");
  for (std::sregex_iterator it(model.begin(), model.end(), heading), end; it != end; ++it)
    sections.insert(std::stoi((*it)[1]));
  REQUIRE(sections.size() >= 11);
  const std::regex citation(R"(model\.md,? secs?\. (\d+))");
  int cited = 0;
  for (const auto& file : text_files(root)) {
    const std::string text = slurp(file);
    for (std::sregex_iterator it(text.begin(), text.end(), citation), end; it != end; ++it) {
      ++cited;
      INFO(file.string() << ": " << (*it)[0]);
      CHECK(sections.count(std::stoi((*it)[1])) == 1);
    }
  }
  CHECK(cited > 50);  // the code cites it throughout; a broken regex would find none
}
