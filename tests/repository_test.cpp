// A self-contained repository: everything the code and the docs cite lives
// inside it. Fails on a reference to a path outside the repository, and on a citation
// "model.md sec. N" whose section src/model.md does not have.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The repository's own text files: those at its top (README, CMake, the tool configs), CI,
// and the sources, configs, sweeps, scripts and tests (not the fuzz corpora and
// dictionaries, which are bytes, nor results/).
std::vector<fs::path> text_files(const fs::path& root) {
  std::vector<fs::path> out;
  for (const auto& entry : fs::directory_iterator(root))  // not .git: a worktree's names its main checkout
    if (entry.is_regular_file() && entry.path().filename() != ".git") out.push_back(entry.path());
  for (const char* dir : {".ci", "src", "configs", "sweeps", "scripts", "tests"}) {
    if (!fs::exists(root / dir)) continue;
    for (const auto& entry : fs::recursive_directory_iterator(root / dir)) {
      if (!entry.is_regular_file()) continue;
      const std::string path = entry.path().string();
      if (path.find("/fuzz/corpus") != std::string::npos || path.find("/fuzz/regressions") != std::string::npos ||
          path.find("__pycache__") != std::string::npos)
        continue;
      const std::string ext = entry.path().extension().string();
      if (ext == ".cpp" || ext == ".hpp" || ext == ".in" || ext == ".md" || ext == ".py" || ext == ".sh" ||
          ext == ".yaml" || ext == ".txt" || ext == ".json" || ext == ".cmake" || ext == ".supp" || ext.empty())
        out.push_back(entry.path());
    }
  }
  return out;
}

// Where a relative reference "../../x/y" in `file` leads, and whether it stays inside.
// From the file's own directory, it is inside when it stays below the root and `x` is
// there (`#include "../random_problems.hpp"` in tests/bench). A path written relative to
// another file (a sweep file's `base: ../configs/...`, quoted in the README or a comment)
// is inside when it climbs one level and `x` is a top-level entry of the repository.
// Anything else leaves the checkout (`../shared/...`, the design notes beside it) or
// names what the repository does not hold.
bool stays_inside(const fs::path& root, const fs::path& file, int climbs, const std::string& first) {
  fs::path dir = fs::relative(file.parent_path(), root);
  int depth = 0;
  for (const auto& part : dir)
    if (part != ".") ++depth;
  if (climbs <= depth) {
    fs::path reached = file.parent_path();
    for (int k = 0; k < climbs; ++k) reached = reached.parent_path();
    if (fs::exists(reached / first)) return true;
  }
  return climbs == 1 && fs::exists(root / first);
}

// Join comment continuation lines: a line break, with the next line's comment marker
// (//, #, *) and the spaces around it, becomes one space, so that "(model.md\n// sec. 9)"
// reads as one citation.
std::string joined_lines(const std::string& text) {
  static const std::regex continuation(R"([ \t]*\r?\n[ \t]*(?:(?://+|#+|\*+)[ \t]*)?)");
  return std::regex_replace(text, continuation, " ");
}

}  // namespace

TEST_CASE("no reference to a path outside the repository", "[unit][repository]") {
  const fs::path root = ROEOPT_SOURCE_DIR;
  // A run of "../" that starts a path (not "x/../y"), and the first name after it.
  const std::regex climbing(R"((?:^|[^A-Za-z0-9_.~$}/-])((?:\.\./)+)([^/\s'"`)\]>,;:]+))");
  // Absolute paths into a home or work directory: a machine's, not the repository's.
  const std::regex absolute(R"((?:^|[^A-Za-z0-9_.~$}-])/(?:home|work|root)/)");
  // The design notes beside the checkout (shared/) are not part of a clone.
  const std::regex named(R"(shared/design)");
  int relative_paths = 0;
  for (const auto& file : text_files(root)) {
    if (file.filename() == "repository_test.cpp") continue;  // this test names the patterns
    const std::string text = slurp(file);
    for (std::sregex_iterator it(text.begin(), text.end(), climbing), end; it != end; ++it) {
      ++relative_paths;
      const int climbs = static_cast<int>((*it)[1].length() / 3);
      INFO(fs::relative(file, root).string() << ": " << (*it)[1] << (*it)[2]);
      CHECK(stays_inside(root, file, climbs, (*it)[2]));
    }
    for (const auto* pattern : {&absolute, &named}) {
      std::smatch m;
      const bool found = std::regex_search(text, m, *pattern);
      INFO(fs::relative(file, root).string() << ": " << (found ? m.str() : std::string()));
      CHECK_FALSE(found);
    }
  }
  CHECK(relative_paths > 10);  // the sweeps' `base: ../configs/...` at least; a broken regex would find none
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
  // "model.md sec. 6", "model.md secs. 3-4, 7", "model.md sec. 2 and 9": every number.
  const std::regex citation(R"(model\.md,? secs?\. (\d+(?:(?:-|, | and )\d+)*))");
  const std::regex number(R"(\d+)");
  int cited = 0;
  for (const auto& file : text_files(root)) {
    const std::string text = joined_lines(slurp(file));
    for (std::sregex_iterator it(text.begin(), text.end(), citation), end; it != end; ++it) {
      ++cited;
      const std::string numbers = (*it)[1];
      for (std::sregex_iterator n(numbers.begin(), numbers.end(), number), none; n != none; ++n) {
        INFO(fs::relative(file, root).string() << ": " << (*it)[0]);
        CHECK(sections.count(std::stoi((*n)[0])) == 1);
      }
    }
  }
  CHECK(cited > 50);  // the code cites it throughout; a broken regex would find none
}

namespace {
// The headings of a Markdown file, without their leading #s.
std::set<std::string> headings_of(const fs::path& path) {
  std::set<std::string> out;
  std::istringstream in(slurp(path));
  for (std::string line; std::getline(in, line);)
    if (line.rfind('#', 0) == 0) out.insert(line.substr(std::min(line.find_first_not_of('#') + 1, line.size())));
  return out;
}
}  // namespace

// The solver's steps live in src/method.md: "1. **Feasibility.**" ... under "## The steps",
// and named sections ("## Singular transfers"). Every "method.md, step N" (or "steps 2-4")
// cited in the code and the docs is one of its steps, every "method.md, Heading" one of
// its headings; a quoted heading after "README", "tests/README.md" or "scripts/README.md"
// ("README, \"The thesis's cases\"") is a heading of that file.
TEST_CASE("every method.md step and README section cited in the code and docs exists", "[unit][repository][readme]") {
  const fs::path root = ROEOPT_SOURCE_DIR;
  const fs::path method = root / "src" / "method.md";
  REQUIRE(fs::exists(method));
  std::set<int> steps;
  {
    const std::string text = slurp(method);
    const auto start = text.find("\n## The steps\n");
    REQUIRE(start != std::string::npos);
    const auto end = text.find("\n## ", start + 1);
    const std::string list = text.substr(start, end - start);
    const std::regex step(R"(\n(\d+)\. \*\*)");
    for (std::sregex_iterator it(list.begin(), list.end(), step), none; it != none; ++it)
      steps.insert(std::stoi((*it)[1]));
  }
  REQUIRE(steps.size() == 6);
  const std::set<std::string> method_headings = headings_of(method);
  const std::map<std::string, fs::path> documents = {{"README", root / "README.md"},
                                                     {"README.md", root / "README.md"},
                                                     {"tests/README.md", root / "tests" / "README.md"},
                                                     {"scripts/README.md", root / "scripts" / "README.md"}};
  const std::regex step_citation(R"(method\.md,? steps? (\d+)(?:-(\d+))?)");
  const std::regex named_citation(R"(method\.md,? ([A-Z][a-z]+(?: [a-z]+)?))");
  // README, "Heading" or README "Heading"; "The thesis's cases" holds an apostrophe.
  const std::regex quoted_citation(R"(((?:tests/|scripts/)?README(?:\.md)?),? "([^"\n]+)\")");
  int cited = 0;
  for (const auto& file : text_files(root)) {
    if (file.filename() == "repository_test.cpp") continue;  // this test names the patterns
    const std::string text = joined_lines(slurp(file));
    const std::string where = fs::relative(file, root).string();
    for (std::sregex_iterator it(text.begin(), text.end(), step_citation), none; it != none; ++it) {
      ++cited;
      INFO(where << ": " << (*it)[0]);
      CHECK(steps.count(std::stoi((*it)[1])) == 1);
      if ((*it)[2].matched) CHECK(steps.count(std::stoi((*it)[2])) == 1);
    }
    for (std::sregex_iterator it(text.begin(), text.end(), named_citation), none; it != none; ++it) {
      const std::string name = (*it)[1];
      if (name == "Steps" || name.rfind("Step", 0) == 0) continue;
      ++cited;
      INFO(where << ": " << (*it)[0]);
      bool found = false;
      for (const auto& h : method_headings) found = found || h.rfind(name, 0) == 0;
      CHECK(found);
    }
    for (std::sregex_iterator it(text.begin(), text.end(), quoted_citation), none; it != none; ++it) {
      const auto doc = documents.find((*it)[1]);
      if (doc == documents.end()) continue;
      ++cited;
      const std::string name = (*it)[2];
      INFO(where << ": " << (*it)[0]);
      REQUIRE(fs::exists(doc->second));
      bool found = false;
      for (const auto& h : headings_of(doc->second)) found = found || h.rfind(name, 0) == 0;
      CHECK(found);
    }
  }
  CHECK(cited > 15);  // the solver's units cite their steps; a broken regex would find none
}

TEST_CASE("no tracked file is one that .gitignore ignores (a tour run would dirty git status)", "[unit][repository]") {
  const fs::path root = ROEOPT_SOURCE_DIR;
  // Outside a git checkout (a source tarball) there is nothing to check.
  if (std::system(("git -C '" + root.string() + "' rev-parse --git-dir >/dev/null 2>&1").c_str()) != 0) return;
  FILE* pipe = ::popen(("git -C '" + root.string() + "' ls-files -ci --exclude-standard").c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::string listed;
  char buffer[256];
  while (std::fgets(buffer, sizeof buffer, pipe)) listed += buffer;
  REQUIRE(::pclose(pipe) == 0);
  INFO("tracked but ignored (git rm --cached them):\n" << listed);
  CHECK(listed.empty());
}
