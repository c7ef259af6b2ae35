// The README's fresh-machine test command is what CI runs (.ci/run): keep them identical.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "io/result_fields.hpp"
#include "io/row_codes.hpp"
#include "io/row_fields.hpp"
#include "io/sweep_config.hpp"
#include "io/text_util.hpp"
#include "solve/solver.hpp"

namespace {
std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
// The README's table that begins with the line `header`, through its last row; "" if none.
std::string readme_table(const std::string& header) {
  const std::string readme = slurp(std::string(ROEOPT_SOURCE_DIR) + "/README.md");
  const auto start = readme.find(header);
  if (start == std::string::npos) return "";
  const auto end = readme.find("\n\n", start);
  return readme.substr(start, end == std::string::npos ? std::string::npos : end - start + 1);
}
// The first command of a script: CI runs the README's command before anything else.
std::string first_command_line(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#' && line.find("set -") != 0 && line.find("cd ") != 0) return line;
  return "";
}
}  // namespace

TEST_CASE(".ci/run runs the README's test command", "[unit][readme]") {
  const std::string root = ROEOPT_SOURCE_DIR;
  const std::string command = first_command_line(slurp(root + "/.ci/run"));
  REQUIRE(!command.empty());
  CHECK(command.find("ctest") != std::string::npos);
  const std::string readme = slurp(root + "/README.md");
  INFO("command: " << command);
  CHECK(readme.find(command) != std::string::npos);
}

// The README's `solver:` table is solver_option_table() rendered: name, default (the
// struct's initialiser, as the resolved YAML prints it), unit, valid values (validate()'s
// rule) and the one-line doc, row for row. Edit the table in src/solve/solver_options.cpp,
// then paste what this prints.
TEST_CASE("the README's solver option table is the option table", "[unit][readme]") {
  const std::string header = "| key | default | unit | valid values | meaning |\n";
  std::string expected = header + "|---|---|---|---|---|\n";
  for (const auto& option : roeopt::solver_option_table()) {
    const std::string value = option.type == roeopt::solver_option_spec::value_type::word
                                  ? std::string("`") + option.word_value(roeopt::solver_options{}) + "`"
                                  : roeopt::format_round_trip(option.default_value());
    expected += std::string("| `") + option.name + "` | " + value + " | " + option.unit + " | " +
                option.valid_values() + " | " + option.doc + " |\n";
  }
  const std::string table = readme_table(header);
  REQUIRE(!table.empty());
  INFO("expected in README.md:\n" << expected);
  CHECK(table == expected);
}

// The README's sweep-key table is sweep_file_keys() rendered: name, required, the one-line
// doc, row for row. Edit the table in src/io/sweep_config.cpp, then paste what this prints.
TEST_CASE("the README's sweep-file key table is the sweep key table", "[unit][readme]") {
  std::string expected = "| sweep key | required | meaning |\n|---|---|---|\n";
  for (const auto& key : roeopt::sweep_file_keys())
    expected += std::string("| `") + key.name + "` | " + (key.required ? "yes" : "no") + " | " + key.doc + " |\n";
  const std::string table = readme_table("| sweep key | required | meaning |\n");
  REQUIRE(!table.empty());
  INFO("expected in README.md:\n" << expected);
  CHECK(table == expected);
}

namespace {
// The units of a directory under src/: a .cpp/.hpp pair or a lone one by its stem, any
// other file by its name ("version.hpp.in"), a directory by its name and a slash.
std::set<std::string> units_in(const std::filesystem::path& dir) {
  std::set<std::string> units;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.empty() || name[0] == '.' || name == "__pycache__") continue;
    const std::string ext = entry.path().extension().string();
    if (entry.is_directory())
      units.insert(name + "/");
    else if (ext == ".cpp" || ext == ".hpp")
      units.insert(entry.path().stem().string());
    else
      units.insert(name);
  }
  return units;
}
}  // namespace

// The README's Layout: one line per directory ("- `src/io/` — ...") and, under each of
// src/'s directories, one line per unit ("  - `sweep_table` — ..."). Every entry of src/
// and every unit in its directories has its line, and every line names something that
// exists, with a few words on what it holds.
// The README's section under the heading line `heading`, up to the next heading of its
// level or above; "" if none.
std::string readme_section(const std::string& heading) {
  std::istringstream readme(slurp(std::string(ROEOPT_SOURCE_DIR) + "/README.md"));
  const auto level = heading.find(' ');  // "### X": 3
  std::string line, section;
  bool inside = false;
  while (std::getline(readme, line)) {
    if (inside && line.rfind('#', 0) == 0 && line.find(' ') <= level) break;
    if (line == heading) inside = true;
    if (inside) section += line + "\n";
  }
  return section;
}

// The README's lists of the table's columns and of the --json keys name every one the code
// writes (io/row_fields.hpp, io/result_fields.hpp), with the codes as the files hold them.
TEST_CASE("the README names every table column and every JSON key the code writes", "[unit][readme]") {
  const std::string table = readme_section("### The HDF5 table");
  REQUIRE(!table.empty());
  CHECK_THAT(table, Catch::Contains("`point_id`"));
  for (const auto& field : roeopt::row_fields()) {
    CHECK_THAT(table, Catch::Contains(std::string("`") + field.name + "`"));
    if (field.count_column) CHECK_THAT(table, Catch::Contains(std::string("`") + field.count_column + "`"));
  }
  CHECK_THAT(table, Catch::Contains(roeopt::row_codes::codes_of(roeopt::row_codes::point_status_by_code)));
  CHECK_THAT(table, Catch::Contains(roeopt::row_codes::codes_of(roeopt::row_codes::warm_start_kind_by_code)));
  const std::string json = readme_section("### JSON output (`--json`)");
  REQUIRE(!json.empty());
  for (const auto& field : roeopt::result_fields())
    CHECK_THAT(json, Catch::Contains(std::string("`") + field.name + "`"));
}

TEST_CASE("the README's Layout has one line for each directory and unit of src/, and no other", "[unit][readme]") {
  namespace fs = std::filesystem;
  const fs::path root = ROEOPT_SOURCE_DIR;
  const std::string readme = slurp((root / "README.md").string());
  const auto start = readme.find("\n## Layout\n");
  REQUIRE(start != std::string::npos);
  const auto end = readme.find("\n## ", start + 1);
  std::istringstream section(readme.substr(start, end == std::string::npos ? std::string::npos : end - start));

  const std::regex top(R"(- `([^`]+)` — \S.*)"), unit(R"(  - `([^`]+)` — \S.*)");
  std::set<std::string> tops;
  std::map<std::string, std::set<std::string>> listed;  // src/<dir>/ -> its units' lines
  std::string current;
  std::size_t unit_lines = 0;
  for (std::string line; std::getline(section, line);) {
    std::smatch m;
    INFO("README Layout line: " << line);
    if (std::regex_match(line, m, top)) {
      current = m[1];
      CHECK(tops.insert(current).second);  // one line each
      CHECK(fs::exists(root / current));
    } else if (std::regex_match(line, m, unit)) {
      ++unit_lines;
      REQUIRE(current.rfind("src/", 0) == 0);  // units only under src/'s directories
      const std::string name = m[1];
      CHECK(listed[current].insert(name).second);
      const fs::path base = root / current;
      const bool exists = name.back() == '/'
                              ? fs::is_directory(base / name)
                              : fs::exists(base / (name + ".cpp")) || fs::exists(base / (name + ".hpp")) ||
                                    fs::is_regular_file(base / name);
      CHECK(exists);
    } else {
      CHECK(line.rfind("- ", 0) != 0);  // a list line in neither form
      CHECK(line.rfind("  - ", 0) != 0);
    }
  }
  CHECK(unit_lines > 60);  // a broken pattern would find none

  for (const auto& entry : fs::directory_iterator(root / "src")) {
    const std::string name = entry.path().filename().string();
    if (name[0] == '.') continue;
    const std::string line = "src/" + name + (entry.is_directory() ? "/" : "");
    {
      INFO("no line in the README's Layout for " << line);
      CHECK(tops.count(line) == 1);
    }
    if (!entry.is_directory()) continue;
    for (const auto& stem : units_in(entry.path())) {
      INFO("no line in the README's Layout for the unit " << stem << " of " << line);
      CHECK(listed[line].count(stem) == 1);
    }
  }
}

// tests/README.md's Reliability table names, for each guarantee, the tests that hold it
// ("| guarantee | `test name`, `another` |"): each is a TEST_CASE of tests/*.cpp.
TEST_CASE("tests/README.md's reliability table names tests that exist", "[unit][readme]") {
  namespace fs = std::filesystem;
  const fs::path root = ROEOPT_SOURCE_DIR;
  std::string sources;
  for (const auto& entry : fs::directory_iterator(root / "tests"))
    if (entry.path().extension() == ".cpp") sources += slurp(entry.path().string());
  const std::string doc = slurp((root / "tests" / "README.md").string());
  const auto start = doc.find("\n## Reliability\n");
  REQUIRE(start != std::string::npos);
  const auto end = doc.find("\n## ", start + 1);
  std::istringstream section(doc.substr(start, end == std::string::npos ? std::string::npos : end - start));
  const std::regex name("`([^`]+)`");
  int rows = 0, names = 0;
  for (std::string line; std::getline(section, line);) {
    if (line.rfind("| ", 0) != 0 || line.rfind("| guarantee", 0) == 0) continue;
    ++rows;
    const std::string last = line.substr(line.rfind(" | ") + 3);  // the test column
    for (std::sregex_iterator it(last.begin(), last.end(), name), none; it != none; ++it) {
      const std::string test = (*it)[1];
      if (test.find(".cpp") != std::string::npos || test.find("ROEOPT_") == 0) continue;  // a file or hook named
      ++names;
      INFO("tests/README.md, Reliability: no TEST_CASE named \"" << test << "\"");
      CHECK(sources.find("TEST_CASE(\"" + test + "\"") != std::string::npos);
    }
  }
  CHECK(rows >= 10);
  CHECK(names >= rows);
}
