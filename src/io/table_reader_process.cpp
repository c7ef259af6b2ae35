// read_table: a table from disk is untrusted (inspect, merge and --resume read files a
// user hands them, or that a crash or a full disk damaged). Debian 12's HDF5 1.10.8
// crashes (SIGSEGV, SIGBUS) or never returns on some corrupt files, inside the
// library (tests/fuzz/hdf5-bugs), which no check before the read can rule out. So the
// file is read in a separate process, which writes what it read to a fresh table of its
// own; the parent then reads that one, which this roeopt has just written. A reader
// that dies, hangs past its time limit or refuses the file is a sweep_file_error of
// kind `corrupt` (or the reader's own kind), naming the file: exit 74, never a crash.
//
// The reader is a new program, never a fork() of this one: the host may have threads
// (OpenMP's pool, a Python user's), and a forked child of a threaded process may call
// only async-signal-safe functions, not HDF5 or malloc. posix_spawn starts the reader
// executable (table_reader_executable: this program itself by default, the roeopt
// executable for the Python module) with the hidden arguments of
// run_table_reader_if_asked, which its main() hands over before anything else.
#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <string>
#include <system_error>

#include "io/sweep_table.hpp"

namespace roeopt {
namespace {

// The child's report through its pipe: the error kind's name, a newline, the message.
void write_all(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    done += static_cast<std::size_t>(n);
  }
}

// Whether this build runs under a sanitizer, whose shadow memory an address-space limit
// would not leave room for.
constexpr bool sanitized_build() {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  return true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
  return true;
#else
  return false;
#endif
#else
  return false;
#endif
}

// The child's address space is bounded: HDF5 sizes some buffers by what a corrupt file
// claims (a 3 GB variable-length string conversion under H5Aread for a 48 KB table,
// tests/fuzz/hdf5-bugs), and without a bound it touched 6 GB before it failed. A table
// holds at most ~1100 times its file size once read (deflate's ratio: hdf5_reader refuses
// any dataset larger), read once and written once to the copy; the child may grow by 1 GiB
// plus twice that beyond what it has when it starts. An allocation past it fails, and
// HDF5's error or std::bad_alloc is a refusal of the file.
void bound_child_memory(std::uintmax_t file_bytes) {
  if (sanitized_build()) return;
  unsigned long long pages = 0;
  if (FILE* statm = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(statm, "%llu", &pages) != 1) pages = 0;
    std::fclose(statm);
  }
  if (pages == 0) return;  // no /proc: no bound rather than a wrong one
  const double now = static_cast<double>(pages) * static_cast<double>(::sysconf(_SC_PAGESIZE));
  const double bound = now + 1073741824.0 + 2.0 * 1100.0 * static_cast<double>(file_bytes);
  if (!(bound < 1e18)) return;
  const rlimit limit{static_cast<rlim_t>(bound), static_cast<rlim_t>(bound)};
  ::setrlimit(RLIMIT_AS, &limit);
}

// The hidden first argument of the reader's command line (run_table_reader_if_asked).
constexpr const char* reader_argument = "__read-table";

int reader_reads(const std::string& path, const std::string& copy_path, std::uintmax_t file_bytes, int report_fd) {
  bound_child_memory(file_bytes);
  int code = 0;
  try {
    write_table(copy_path, read_table_in_process(path));
  } catch (const sweep_file_error& e) {
    write_all(report_fd, std::string(to_string(e.kind())) + "\n" + e.what());
    code = 1;
  } catch (const std::exception& e) {
    write_all(report_fd, std::string("corrupt\n") + path + ": " + e.what());
    code = 1;
  } catch (...) {
    code = 2;
  }
  ::close(report_fd);
  return code;
}

std::mutex& reader_executable_mutex() {
  static std::mutex m;
  return m;
}
std::string& reader_executable_path() {
  static std::string path = "/proc/self/exe";  // this program: its main() runs the reader
  return path;
}

// A temporary file name of our own (mkstemp), removed by the destructor.
struct temporary_file {
  std::string path;
  temporary_file() {
    std::string pattern = (std::filesystem::temp_directory_path() / "roeopt-table-XXXXXX").string();
    const int fd = ::mkstemp(pattern.data());
    if (fd < 0) throw sweep_file_error("cannot create a temporary file in " + pattern + ": " + std::strerror(errno));
    ::close(fd);
    path = pattern;
  }
  ~temporary_file() {
    std::error_code ignored;
    std::filesystem::remove(path, ignored);
  }
  temporary_file(const temporary_file&) = delete;
  temporary_file& operator=(const temporary_file&) = delete;
};

std::string signal_name(int signal_number) {
  const char* name = ::strsignal(signal_number);
  return "signal " + std::to_string(signal_number) + (name ? std::string(" (") + name + ")" : std::string());
}

// What the reader wrote through its pipe, and whether the time limit passed first.
struct child_report {
  std::string text;
  bool timed_out = false;
};

// Reads the report while waiting (a long message must not block the child on a full
// pipe), until the child closes its end or `limit_s` passes.
child_report read_report(int fd, double limit_s) {
  child_report report;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(limit_s);
  for (;;) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      report.timed_out = true;
      break;
    }
    pollfd waiting{fd, POLLIN, 0};
    const int ready = ::poll(&waiting, 1, static_cast<int>(std::min<long long>(left.count(), 1000)));
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) continue;
    char buffer[4096];
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // the child closed its end: it is done
    if (report.text.size() < max_message_bytes) report.text.append(buffer, static_cast<std::size_t>(n));
  }
  return report;
}

// Throws the sweep_file_error naming `path` of a reader that did not read it cleanly
// (timed out, killed by a signal, refused it, or failed); returns if it exited 0.
void refuse_unless_read(const std::string& path, double limit_s, const child_report& report, int status) {
  if (report.timed_out) {
    throw sweep_file_error(sweep_error_kind::corrupt,
                           path + ": reading it did not finish in " + std::to_string(static_cast<long>(limit_s)) +
                               " s (the HDF5 library hangs on some corrupt files); refusing it");
  }
  if (WIFSIGNALED(status)) {
    throw sweep_file_error(sweep_error_kind::corrupt, path + ": the HDF5 library crashed reading it, " +
                                                          signal_name(WTERMSIG(status)) +
                                                          ": the file is corrupt; refusing it");
  }
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  const std::string& text = report.text;
  if (code == 1 && !text.empty()) {
    const auto newline = text.find('\n');
    sweep_error_kind kind = sweep_error_kind::corrupt;
    if (newline != std::string::npos) {
      try {
        kind = to_sweep_error_kind(text.substr(0, newline));
      } catch (const std::invalid_argument&) {
      }
    }
    throw sweep_file_error(kind, newline == std::string::npos ? text : text.substr(newline + 1));
  }
  // Exit 1 with no report: a sanitizer's report in a sanitized build (it exits 1).
  if (code != 0)
    throw sweep_file_error(sweep_error_kind::corrupt, path + ": could not be read (the reading process failed, exit " +
                                                          std::to_string(code) + "): the file is corrupt; refusing it");
}

}  // namespace

double table_read_time_limit_s(std::uintmax_t file_bytes) {
  if (const char* hook = std::getenv("ROEOPT_TABLE_READ_LIMIT_S")) {
    char* end = nullptr;
    const double value = std::strtod(hook, &end);
    if (end != hook && value > 0 && value < 1e6) return value;
  }
  // A table of 10^6 rows (~200 MB) reads in seconds; 60 s plus 1 s per 4 MB leaves an
  // order of magnitude to a slow disk, and bounds a hang.
  return 60.0 + static_cast<double>(file_bytes) / (4.0 * 1024 * 1024);
}

void set_table_reader_executable(const std::string& path) {
  const std::lock_guard<std::mutex> lock(reader_executable_mutex());
  reader_executable_path() = path;
}

std::string table_reader_executable() {
  const std::lock_guard<std::mutex> lock(reader_executable_mutex());
  return reader_executable_path();
}

int run_table_reader_if_asked(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], reader_argument) != 0) return -1;
  if (argc != 5) return 2;
  // SOURCE COPY BYTES; the report goes to standard output (the parent's pipe).
  char* end = nullptr;
  const unsigned long long bytes = std::strtoull(argv[4], &end, 10);
  return reader_reads(argv[2], argv[3], end != argv[4] ? bytes : 0, STDOUT_FILENO);
}

sweep_table read_table(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw sweep_file_error(path + ": no such file");
  const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
  const double limit_s = table_read_time_limit_s(ec ? 0 : bytes);
  const temporary_file copy;
  int report[2];
  if (::pipe2(report, O_CLOEXEC) != 0)
    throw sweep_file_error(std::string("cannot create a pipe: ") + std::strerror(errno));
  // The reader's standard output is the pipe's write end (dup2 clears its close-on-exec);
  // every other descriptor of this process is closed in it by O_CLOEXEC or stays as it is.
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, report[1], STDOUT_FILENO);
  const std::string executable = table_reader_executable();
  const std::string size_text = std::to_string(ec ? 0 : bytes);
  std::string argument = reader_argument, source = path, copy_path = copy.path;
  char* const arguments[] = {const_cast<char*>(executable.c_str()), argument.data(), source.data(), copy_path.data(),
                             const_cast<char*>(size_text.c_str()),  nullptr};
  pid_t child = -1;
  const int spawned = ::posix_spawn(&child, executable.c_str(), &actions, nullptr, arguments, environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(report[1]);
  if (spawned != 0) {
    ::close(report[0]);
    throw sweep_file_error(std::string("cannot start the process that reads ") + path + " (" + executable +
                           "): " + std::strerror(spawned));
  }
  const child_report reported = read_report(report[0], limit_s);
  ::close(report[0]);
  if (reported.timed_out) ::kill(child, SIGKILL);
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  // write_table's own temporary (path.tmp-<pid>), left if the reader died writing it.
  std::error_code ignored;
  std::filesystem::remove(copy.path + ".tmp-" + std::to_string(static_cast<long long>(child)), ignored);
  refuse_unless_read(path, limit_s, reported, status);
  // The copy was written by this roeopt from what the reader read: safe to read here.
  try {
    return read_table_in_process(copy.path);
  } catch (const sweep_file_error& e) {
    throw sweep_file_error(e.kind(), path + ": its copy could not be read back: " + e.what());
  }
}

}  // namespace roeopt
