// The README's fresh-machine test command is what CI runs (.ci/run): keep them identical.
#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>
#include <string>

namespace {
std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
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
