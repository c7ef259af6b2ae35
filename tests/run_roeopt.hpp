#pragma once
// Runs the roeopt executable as a user would, for the tests that run it end to end
// ([cli] and the CLI cases of the sweep, impulsive and config tests): one runner for all.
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

// Where the binary's stderr goes: to `err` (separate), or into `out` in the order the two
// were written, as a terminal shows them (merged; `err` stays empty).
enum class output_streams { separate, merged };

// `WRAPPER roeopt ARGS` through the shell (WRAPPER: what the binary runs under, such as
// "env A=1", "prlimit --as=N" or "ulimit -f N; exec", or empty), capturing its output in
// the scratch directory `tag` (one call at a time per tag: the files are overwritten).
inline run_result run_roeopt_under(const std::string& wrapper, const std::string& args, const std::string& tag,
                                   output_streams streams = output_streams::separate) {
  const auto dir = scratch_dir(tag);
  const auto out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string redirect = streams == output_streams::merged ? " 2>&1" : " 2>'" + err.string() + "'";
  const std::string command = (wrapper.empty() ? "" : wrapper + " ") + "'" + ROEOPT_BINARY + "' " + args + " >'" +
                              out.string() + "'" + redirect;
  const int status = std::system(command.c_str());
  run_result result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = read_text(out);
  if (streams == output_streams::separate) result.err = read_text(err);
  return result;
}

// `ENV roeopt ARGS` (ENV: assignments such as "A=1", or empty), stdout and stderr apart.
inline run_result run_roeopt_env(const std::string& env, const std::string& args, const std::string& tag) {
  return run_roeopt_under(env.empty() ? "" : "env " + env, args, tag);
}

inline run_result run_roeopt(const std::string& args, const std::string& tag = "run") {
  return run_roeopt_env("", args, tag);
}

}  // namespace roeopt::test
