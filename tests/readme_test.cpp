// The README's fresh-machine test command is what CI runs (.ci/run): keep them identical.
#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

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
