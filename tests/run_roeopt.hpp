#pragma once
// Runs the roeopt executable as a user would, for the end-to-end ([cli]) tests.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace roeopt::test {

struct run_result {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

// A scratch directory of this test process (under the system's temporary directory).
inline std::filesystem::path scratch_dir(const std::string& tag) {
  const auto dir = std::filesystem::temp_directory_path() / ("roeopt-" + tag + "-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// `ENV roeopt ARGS` through the shell (ENV: assignments such as "A=1", or empty),
// capturing stdout and stderr in the scratch directory `tag`.
inline run_result run_roeopt_env(const std::string& env, const std::string& args, const std::string& tag) {
  const auto dir = scratch_dir(tag);
  const auto out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string command = (env.empty() ? "" : "env " + env + " ") + "'" + ROEOPT_BINARY + "' " + args + " >'" +
                              out.string() + "' 2>'" + err.string() + "'";
  const int status = std::system(command.c_str());
  run_result result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = read_text(out);
  result.err = read_text(err);
  return result;
}

inline run_result run_roeopt(const std::string& args, const std::string& tag = "run") {
  return run_roeopt_env("", args, tag);
}

}  // namespace roeopt::test
