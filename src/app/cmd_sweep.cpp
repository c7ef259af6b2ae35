// roeopt sweep / merge / inspect.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>

#include "app/commands.hpp"
#include "io/sweep_config.hpp"
#include "io/sweep_session.hpp"
#include "io/sweep_table.hpp"
#include "io/output_lock.hpp"
#include "io/sweep_journal.hpp"
#include "io/text_util.hpp"
#include "roeopt_version.hpp"
#include "sweep/sweep_grid.hpp"
#include "sweep/sweep_runner.hpp"
#include "solve/isp_trade.hpp"
#include "solve/passive_safety.hpp"
#include "solve/truth_check.hpp"

namespace roeopt::app {

namespace {

std::atomic<bool> g_stop{false};

// The exit code of a file error, by its kind (commands.hpp).
int exit_code_of(sweep_error_kind kind) {
  switch (kind) {
    case sweep_error_kind::mismatch:
    case sweep_error_kind::version_changed: return exit_bad_config;
    case sweep_error_kind::locked: return exit_locked;
    case sweep_error_kind::needs_resume: return exit_usage;
    case sweep_error_kind::io:
    case sweep_error_kind::corrupt: return exit_io_error;
  }
  return exit_io_error;
}

extern "C" void on_stop_signal(int) {
  g_stop.store(true);
  static const char note[] = "\nroeopt: stopping after the points in progress (press Ctrl-C again to kill)\n";
  [[maybe_unused]] const auto ignored = ::write(STDERR_FILENO, note, sizeof note - 1);
}

// SIGINT and SIGTERM (what SLURM sends at a time limit) stop the sweep between points;
// SA_RESETHAND makes a second signal kill as usual.
class stop_signals {
 public:
  stop_signals() {
    struct sigaction action {};
    action.sa_handler = on_stop_signal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESETHAND;
    sigaction(SIGINT, &action, &m_old_int);
    sigaction(SIGTERM, &action, &m_old_term);
  }
  ~stop_signals() {
    sigaction(SIGINT, &m_old_int, nullptr);
    sigaction(SIGTERM, &m_old_term, nullptr);
  }
  stop_signals(const stop_signals&) = delete;
  stop_signals& operator=(const stop_signals&) = delete;

 private:
  struct sigaction m_old_int {
  }, m_old_term{};
};

// Always h:mm:ss ("0:08:25"): "8:25" could be read as hours and minutes.
std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "-:--:--";
  const long long s = std::llround(seconds);
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%lld:%02lld:%02lld", s / 3600, (s / 60) % 60, s % 60);
  return buffer;
}

// A rate as people write it: "1400 points/s", "27.9 points/s", never "1.4e+03".
std::string format_rate(double per_second) {
  if (!std::isfinite(per_second)) return "-";
  if (per_second >= 100) return std::to_string(std::llround(per_second));
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, per_second >= 10 ? "%.1f" : per_second >= 1 ? "%.2f" : "%.3g", per_second);
  return buffer;
}

// Progress on stderr: a single rewritten line on a terminal, a log line every few
// seconds otherwise (so batch logs stay readable).
class progress_printer {
 public:
  enum class mode { bar, log, none };
  progress_printer(mode how, std::int64_t already_done, std::ostream& err)
      : m_mode(how), m_start_done(already_done), m_err(err) {}

  void update(const sweep::run_counts& counts, bool final = false) {
    if (m_mode == mode::none) return;
    const auto now = std::chrono::steady_clock::now();
    const double since_print = std::chrono::duration<double>(now - m_last_print).count();
    const double interval = m_mode == mode::bar ? 0.2 : 10.0;
    if (!final && since_print < interval && m_printed) return;
    m_last_print = now;
    m_printed = true;
    const double elapsed = std::chrono::duration<double>(now - m_start).count();
    const auto fresh = counts.done - m_start_done;
    const double rate = elapsed > 0 ? static_cast<double>(fresh) / elapsed : 0.0;
    const double eta = rate > 0 ? static_cast<double>(counts.total - counts.done) / rate : NAN;
    std::ostringstream line;
    line << counts.done << "/" << counts.total << " points";
    if (counts.total > 0)
      line << " ("
           << format_significant(100.0 * static_cast<double>(counts.done) / static_cast<double>(counts.total), 3)
           << "%)";
    line << "  converged " << counts.converged << "  infeasible " << counts.infeasible << "  failed " << counts.failed
         << "  " << format_rate(rate) << " points/s  "
         << (final ? "elapsed " + format_duration(elapsed) : "ETA " + format_duration(eta));
    if (m_mode == mode::bar) {
      m_err << "\r" << line.str() << "\033[K" << (final ? "\n" : "") << std::flush;
    } else {
      m_err << "sweep: " << line.str() << std::endl;
    }
  }

 private:
  mode m_mode;
  std::int64_t m_start_done;
  std::ostream& m_err;
  bool m_printed = false;
  std::chrono::steady_clock::time_point m_start = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point m_last_print = m_start;
};

struct sweep_options {
  std::string file;
  int threads = 0;
  std::string out;
  bool resume = false;
  bool retry_failed = false;
  bool dry_run = false;
  bool allow_version_change = false;
  bool force = false;  // --force: solve again over an existing table or journal
  std::string shard;
  std::string progress = "auto";
  std::string truth_model;         // --truth two-body|j2: the base config's truth.model
  bool refine = false;             // --refine: its truth.refine
  std::vector<std::string> truth;  // "truth.KEY=VALUE" set in the base after those (roeopt.sweep's truth=)
  // Where the run's report and progress go: the process's std::cout and std::cerr for
  // the command line, streams of its own for the Python module (which must not swap
  // std::cout's buffer under the host's other threads).
  std::ostream* console_out = &std::cout;
  std::ostream* console_err = &std::cerr;
};

std::string default_shard_path(const std::string& output, int k, int n) {
  std::filesystem::path path(output);
  const std::string stem = path.extension() == ".h5" ? path.stem().string() : path.filename().string();
  return (path.parent_path() / (stem + ".shard-" + std::to_string(k) + "-of-" + std::to_string(n) + ".h5")).string();
}

void print_plan(const sweep_definition& sweep, const sweep::continuation_plan& plan, const sweep::id_range& range,
                int k, int n, const std::string& out, std::ostream& console) {
  console << "sweep " << sweep.source_path << ": " << sweep.size() << " points (";
  const auto shape = sweep.shape();
  for (std::size_t d = 0; d < shape.size(); ++d) console << (d ? " x " : "") << shape[d];
  console << "), hash " << sweep.hash << "\n";
  console << "base: " << sweep.base_path << "\n";
  for (std::size_t d = 0; d < sweep.dimensions.size(); ++d)
    for (const auto& p : sweep.dimensions[d].parameters)
      console << "axis " << d << ": " << p.name << " [" << p.units << "] " << p.values.size() << " values, "
              << format_significant(p.values.front(), 10) << " .. " << format_significant(p.values.back(), 10) << "\n";
  std::size_t chains = 0;
  for (const auto& stage : plan.stages()) chains += stage.size();
  console << "warm-start plan: root point " << plan.root() << ", " << plan.stages().size() << " stages, " << chains
          << " chains\n";
  if (n > 1)
    console << "shard " << k << "/" << n << ": points " << range.begin << " .. " << range.end - 1 << " ("
            << range.size() << " points)\n";
  console << "output: " << out << " (journal " << journal_path_for(out) << ")\n";
}

// What a run solves: the sweep file (--truth and --refine set in its base), the shard
// and the output path.
struct sweep_plan {
  sweep_definition sweep;
  int shard_k = 1, shard_n = 1;
  std::string out;
};

// K/N of --shard into the plan; the exit code that refuses it, printed, otherwise.
std::optional<int> parse_shard(const std::string& shard, sweep_plan& plan, std::ostream& err) {
  if (shard.empty()) return std::nullopt;
  char tail = 0;
  int& k = plan.shard_k;
  int& n = plan.shard_n;
  if (std::sscanf(shard.c_str(), "%d/%d%c", &k, &n, &tail) != 2 || n < 1 || k < 1 || k > n) {
    err << "roeopt sweep: --shard '" << shard << "' must be K/N with 1 <= K <= N\n";
    return exit_usage;
  }
  if (n > plan.sweep.size()) {
    err << "roeopt sweep: --shard " << shard << ": more shards than the " << plan.sweep.size() << " points\n";
    return exit_usage;
  }
  if (!sweep::is_valid_shard(plan.sweep.size(), k, n)) {
    err << "roeopt sweep: --shard " << shard << ": at most " << sweep::max_shards << " shards\n";
    return exit_usage;
  }
  return std::nullopt;
}

// The plan of the options; the exit code that refuses them, printed, otherwise.
std::optional<int> plan_sweep(const sweep_options& opt, sweep_plan& plan) {
  try {
    plan.sweep = load_sweep_file(opt.file);
    // --truth and --refine fly every point's answer: they set the base config's truth
    // block, so that they are part of the sweep's hash and stored config; errors name them.
    std::vector<flag_assignment> truth;
    if (!opt.truth_model.empty()) truth.push_back({"--truth", "truth.model=" + opt.truth_model});
    if (opt.refine) truth.push_back({"--refine", "truth.refine=true"});
    for (const auto& assignment : opt.truth) truth.push_back({"--truth", assignment});
    if (opt.refine && opt.truth_model.empty() &&
        !config_document::parse(plan.sweep.base_text, plan.sweep.base_path).resolve().truth.enabled) {
      (*opt.console_err)
          << "roeopt sweep: --refine needs --truth (or a truth: block with its model in the base config)\n";
      return exit_bad_config;
    }
    override_base(plan.sweep, truth);
  } catch (const config_error& e) {
    (*opt.console_err) << "roeopt sweep: " << e.what() << "\n";
    return exit_bad_config;
  }
  if (auto refused = parse_shard(opt.shard, plan, *opt.console_err)) return refused;
  plan.out = opt.out;
  if (plan.out.empty()) {
    if (plan.sweep.output_path.empty()) {
      (*opt.console_err) << "roeopt sweep: " << opt.file << ": no `output:` in the sweep file and no --out\n";
      return exit_usage;
    }
    plan.out = plan.shard_n > 1 ? default_shard_path(plan.sweep.output_path, plan.shard_k, plan.shard_n)
                                : plan.sweep.output_path;
  }
  return std::nullopt;
}

// The header of the table the plan writes (its thread count is the run's).
table_header header_of(const sweep_plan& plan, std::int64_t total_points) {
  const sweep_definition& sweep = plan.sweep;
  table_header header;
  header.sweep_hash = sweep.hash;
  header.total_points = total_points;
  header.shape = sweep.shape();
  for (std::size_t d = 0; d < sweep.dimensions.size(); ++d)
    for (const auto& p : sweep.dimensions[d].parameters) header.axes.push_back({p.name, d, p.values, p.units});
  header.shard_index = plan.shard_k;
  header.shard_count = plan.shard_n;
  header.sweep_yaml = sweep.resolved_yaml;
  header.base_yaml = sweep.base_text;
  return header;
}

progress_printer::mode progress_mode(const std::string& progress) {
  if (progress == "none") return progress_printer::mode::none;
  if (progress == "bar" || (progress == "auto" && ::isatty(STDERR_FILENO))) return progress_printer::mode::bar;
  return progress_printer::mode::log;
}

// The --truth/--refine flags of a run, as typed.
std::string truth_flags(const std::string& model, bool refine) {
  std::string out = model.empty() ? "" : "--truth " + model;
  if (refine) out += std::string(out.empty() ? "" : " ") + "--refine";
  return out.empty() ? "no --truth or --refine" : out;
}

// Where a resume is refused for another sweep: the flags of the earlier run, when the
// sweep file and base are this run's and only --truth/--refine differ (the hash of each
// flag combination against the stored one), as a hint; empty otherwise.
std::string flags_hint(const sweep_options& opt, const sweep_plan& plan) {
  std::string stored;
  try {
    const std::string journal = journal_path_for(plan.out);
    stored = std::filesystem::exists(journal) ? journal_reader(journal).header().sweep_hash
                                              : read_table(plan.out).header.sweep_hash;
  } catch (const std::exception&) {
    return {};
  }
  if (!opt.truth.empty()) return {};  // (roeopt.sweep's truth dict: no flags to name)
  for (const std::string model : {"", "two-body", "j2"})
    for (const bool refine : {false, true}) {
      if (refine && model.empty()) continue;
      if (model == opt.truth_model && refine == opt.refine) continue;
      sweep_definition variant = load_sweep_file(opt.file);
      std::vector<flag_assignment> flags;
      if (!model.empty()) flags.push_back({"--truth", "truth.model=" + model});
      if (refine) flags.push_back({"--refine", "truth.refine=true"});
      try {
        override_base(variant, flags);
      } catch (const config_error&) {
        continue;  // (j2 truth refused for this base)
      }
      if (variant.hash == stored)
        return "the sweep file and its base are unchanged: that run had " + truth_flags(model, refine) + ", this one " +
               truth_flags(opt.truth_model, opt.refine) + ". Repeat that run's flags with --resume.";
    }
  return {};
}

// Solves the points of the plan's shard that no earlier run recorded, into the journal
// and then the table (the session, io/sweep_session.hpp, decides what is resumed; here
// its errors become exit codes by their kind), and prints the summary.
int solve_points(const sweep_options& opt, const sweep_plan& plan, const sweep::continuation_plan& continuation,
                 const sweep::id_range& range, const sweep_expander& expander, std::int64_t total_points) {
  const sweep_run_identity identity{plan.sweep.hash, total_points,           plan.shard_k,
                                    plan.shard_n,    roeopt::version_string, roeopt::git_commit};
  std::optional<sweep_session> session;
  // The rows of earlier runs seed the warm starts of their descendants; the runner goes
  // before the final write.
  std::optional<sweep::sweep_runner> runner;
  std::int64_t already = 0;
  try {
    session.emplace(plan.out, identity, range,
                    resume_options{opt.resume, opt.retry_failed, opt.allow_version_change, opt.force});
    for (const auto& note : session->notes()) (*opt.console_err) << "roeopt sweep: " << note << "\n";
    if (session->start() == resume_start::complete) {
      (*opt.console_err) << "roeopt sweep: " << plan.out << " is complete; nothing to do\n";
      return exit_converged;
    }
    runner.emplace(continuation, range);
    already = session->seed(*runner);
  } catch (const sweep_file_error& e) {
    (*opt.console_err) << "roeopt sweep: " << e.what() << "\n";
    if (e.kind() == sweep_error_kind::mismatch) {
      const std::string hint = flags_hint(opt, plan);
      if (!hint.empty()) (*opt.console_err) << "roeopt sweep: " << hint << "\n";
    }
    return exit_code_of(e.kind());
  }
  const std::string jpath = session->journal_path();
  progress_printer progress(progress_mode(opt.progress), already, *opt.console_err);

  // Rows live only in the journal, whatever the size of the grid: what memory holds per
  // point is the runner's 4 bytes of state (its costates are freed once no point left
  // needs them). The table is streamed from the journal at the end.
  sweep_journal& journal = session->journal();
  sweep::runner_callbacks callbacks;
  const bool optimal_isp = plan.sweep.optimal_isp;
  const bool eclipse_free_reference = plan.sweep.eclipse_free_reference;
  callbacks.solve = [&expander, optimal_isp, eclipse_free_reference](std::int64_t id,
                                                                     const std::optional<costate_guess>& guess) {
    const auto config = expander.point_config(id, config_text::skipped);  // validated before the run
    solve_result result = optimal_isp
                              ? solve_at_optimal_isp(config.problem, config.solver, config.truth)
                              : solve_with_truth(config.problem, config.solver, guess, config.truth, config.operations);
    add_passive_safety(config.problem, config.solver, config.safety, result);
    if (eclipse_free_reference) add_eclipse_free_reference(config, optimal_isp, result);
    return result;
  };
  callbacks.record = [&](const sweep::point_row& row) { journal.append(row); };
  callbacks.progress = [&](const sweep::run_counts& counts) { progress.update(counts); };

  g_stop.store(false);
  sweep::run_outcome outcome;
  const auto started = std::chrono::steady_clock::now();
  try {
    const stop_signals signals;
    sweep::runner_options options;
    options.threads = opt.threads;
    options.stop = &g_stop;
    outcome = runner->run(callbacks, options);
    runner.reset();
    journal.sync();
  } catch (const sweep_file_error& e) {
    (*opt.console_err) << "\nroeopt sweep: " << e.what() << "\nthe journal " << jpath
                       << " holds every point recorded so far; free space and rerun with --resume\n";
    return exit_io_error;
  }
  progress.update(outcome.counts, true);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

  if (outcome.interrupted) {
    session->close_journal();
    (*opt.console_err) << "interrupted: " << outcome.counts.done << " of " << outcome.counts.total
                       << " points done; rerun with --resume\n";
    return exit_interrupted;
  }

  table_header header = header_of(plan, total_points);
  header.threads = outcome.threads;
  try {
    session->finish(header);
  } catch (const std::exception& e) {
    (*opt.console_err) << "roeopt sweep: " << e.what() << "\nthe journal " << jpath
                       << " is kept; rerun with --resume\n";
    return exit_io_error;
  }
  const auto& c = outcome.counts;
  (*opt.console_out) << "wrote " << plan.out << ": " << c.total << " points (converged " << c.converged
                     << ", infeasible " << c.infeasible << ", failed " << c.failed << "), " << c.solved_now
                     << " solved now";
  if (c.helpers > 0) (*opt.console_out) << " (+" << c.helpers << " warm-start ancestors outside the shard)";
  (*opt.console_out) << " in " << format_significant(wall, 3) << " s on " << outcome.threads << " threads\n";
  // The table is written either way; failed rows need attention, so say so in the code.
  return c.failed > 0 ? exit_not_converged : exit_converged;
}

int run_sweep(const sweep_options& opt) {
  sweep_plan plan;
  if (auto refused = plan_sweep(opt, plan)) return *refused;
  const sweep::sweep_grid grid(plan.sweep.shape());
  const sweep::continuation_plan continuation(grid);
  const sweep::id_range range = sweep::shard_range(grid.size(), plan.shard_k, plan.shard_n);

  // Every point becomes a validated config before anything is solved: a typo in an
  // axis is exit 65 now, not 10,000 failed rows later. The configs are not kept (they
  // would be ~300 bytes a point): the solve callback builds each one again, by the same
  // point_config, a function of the sweep file, the base text and the id only, so it
  // gives the same config and cannot fail where it passed here.
  std::optional<sweep_expander> expander;
  try {
    expander.emplace(plan.sweep);
    sweep::parallel_for(grid.size(), opt.threads,
                        [&](std::int64_t id) { expander->point_config(id, config_text::skipped); });
  } catch (const config_error& e) {
    (*opt.console_err) << "roeopt sweep: " << e.what() << "\n";
    return exit_bad_config;
  }
  if (opt.dry_run) {
    print_plan(plan.sweep, continuation, range, plan.shard_k, plan.shard_n, plan.out, *opt.console_out);
    (*opt.console_out) << "all " << grid.size() << " point configs are valid; nothing solved (--dry-run)\n";
    return exit_converged;
  }
  return solve_points(opt, plan, continuation, range, *expander, grid.size());
}

// The truth columns of a sweep flown with --truth (nothing when no row was flown): the
// real miss of the flown rows, and the refinement's rounds and delta-v change.
void print_truth_summary(const std::vector<sweep::point_row>& rows) {
  std::vector<double> miss, change;
  double rounds_sum = 0;
  std::int32_t rounds_max = 0;
  std::int64_t refined = 0;
  for (const auto& row : rows) {
    if (row.truth_terminal_error_m) miss.push_back(*row.truth_terminal_error_m);
    if (row.truth_delta_v_change_mps) change.push_back(*row.truth_delta_v_change_mps);
    if (row.truth_refine_iterations && *row.truth_refine_iterations > 0) {
      ++refined;
      rounds_sum += *row.truth_refine_iterations;
      rounds_max = std::max(rounds_max, *row.truth_refine_iterations);
    }
  }
  if (miss.empty()) return;
  std::sort(miss.begin(), miss.end());
  std::cout << "truth_terminal_error_m (" << miss.size() << " flown rows): median "
            << format_significant(miss[miss.size() / 2], 4) << " m, max " << format_significant(miss.back(), 4)
            << " m\n";
  if (refined > 0) {
    const auto [low, high] = std::minmax_element(change.begin(), change.end());
    std::cout << "truth refinement (" << refined << " rows): rounds mean "
              << format_significant(rounds_sum / static_cast<double>(refined), 3) << ", max " << rounds_max
              << "; truth_delta_v_change_mps " << format_significant(*low, 4) << " .. " << format_significant(*high, 4)
              << "\n";
  }
}

int run_inspect(const std::string& path) {
  sweep_table table;
  try {
    table = read_table(path);
  } catch (const sweep_file_error& e) {
    std::cerr << "roeopt inspect: " << e.what() << "\n";
    return exit_io_error;
  }
  const auto& h = table.header;
  std::cout << path << ": roeopt sweep table, roeopt " << h.roeopt_version << " (" << h.git_commit << "), created "
            << h.created_utc << ", " << h.threads << " threads\n";
  std::cout << "grid ";
  for (std::size_t d = 0; d < h.shape.size(); ++d) std::cout << (d ? " x " : "") << h.shape[d];
  std::cout << " = " << h.total_points << " points; " << table.rows.size() << " rows";
  if (h.shard_count > 1)
    std::cout << " (shard " << h.shard_index << "/" << h.shard_count << ")";
  else if (static_cast<std::int64_t>(table.rows.size()) == h.total_points)
    std::cout << " (complete)";
  std::cout << "; sweep hash " << h.sweep_hash << "\n";
  for (const auto& axis : h.axes)
    std::cout << "axis " << axis.dimension << ": " << axis.name << " [" << axis.units << "] " << axis.values.size()
              << " values, " << format_significant(axis.values.front(), 10) << " .. "
              << format_significant(axis.values.back(), 10) << "\n";
  std::map<sweep::point_status, std::int64_t> by_status;
  double dv_min = INFINITY, dv_max = -INFINITY, prop_min = INFINITY, prop_max = -INFINITY, time_sum = 0, time_max = 0;
  double warm_iterations = 0, cold_iterations = 0;
  std::int64_t warm = 0, cold = 0;
  for (const auto& row : table.rows) {
    ++by_status[row.status];
    if (std::isfinite(row.solve_time_s)) {
      time_sum += row.solve_time_s;
      time_max = std::max(time_max, row.solve_time_s);
    }
    if (row.status != sweep::point_status::converged) continue;
    if (row.delta_v_mps) {
      dv_min = std::min(dv_min, *row.delta_v_mps);
      dv_max = std::max(dv_max, *row.delta_v_mps);
    }
    if (row.propellant_kg) {
      prop_min = std::min(prop_min, *row.propellant_kg);
      prop_max = std::max(prop_max, *row.propellant_kg);
    }
    (row.warm_start_from ? warm_iterations : cold_iterations) += row.iterations;
    ++(row.warm_start_from ? warm : cold);
  }
  std::cout << "status: converged " << by_status[sweep::point_status::converged] << ", infeasible "
            << by_status[sweep::point_status::infeasible] << ", failed " << by_status[sweep::point_status::failed]
            << "\n";
  if (by_status[sweep::point_status::converged] > 0) {
    std::cout << "delta_v_mps (converged): " << format_significant(dv_min, 6) << " .. " << format_significant(dv_max, 6)
              << "\n";
    std::cout << "propellant_kg (converged): " << format_significant(prop_min, 6) << " .. "
              << format_significant(prop_max, 6) << "\n";
    std::cout << "Newton iterations (converged): warm-started " << warm << " points, mean "
              << format_significant(warm ? warm_iterations / static_cast<double>(warm) : NAN, 3) << "; cold " << cold
              << " points, mean " << format_significant(cold ? cold_iterations / static_cast<double>(cold) : NAN, 3)
              << "\n";
  }
  print_truth_summary(table.rows);
  std::cout << "solve time: " << format_significant(time_sum, 4) << " s summed over points, mean "
            << format_significant(table.rows.empty() ? 0 : 1e3 * time_sum / static_cast<double>(table.rows.size()), 3)
            << " ms, max " << format_significant(1e3 * time_max, 3) << " ms\n";
  const auto first_failed = std::find_if(table.rows.begin(), table.rows.end(),
                                         [](const auto& r) { return r.status == sweep::point_status::failed; });
  if (first_failed != table.rows.end())
    std::cout << "first failed point " << first_failed->point_id << ": " << first_failed->message << "\n";
  return exit_converged;
}

int run_merge(const std::string& out, const std::vector<std::string>& shards) {
  try {
    const output_lock lock(out);  // the lock a sweep writing `out` holds
    const auto merged = merge_tables(shards);
    write_table(out, merged);
    std::cout << "merged " << shards.size() << " shard files into " << out << ": " << merged.rows.size() << " points\n";
    return exit_converged;
  } catch (const sweep_file_error& e) {
    std::cerr << "roeopt merge: " << e.what() << "\n";
    // Inconsistent shards are a data error, unreadable files an I/O error, a locked output a retry.
    return exit_code_of(e.kind());
  }
}

}  // namespace

int run_sweep_command(const std::string& file, int threads, const std::string& out, bool resume, bool retry_failed,
                      const std::string& progress, const std::vector<std::string>& truth, bool force,
                      std::ostream& console_out, std::ostream& console_err) {
  sweep_options opt;
  opt.console_out = &console_out;
  opt.console_err = &console_err;
  opt.file = file;
  opt.threads = threads;
  opt.out = out;
  opt.resume = resume;
  opt.retry_failed = retry_failed;
  opt.progress = progress;
  opt.truth = truth;
  opt.force = force;
  return run_sweep(opt);
}

command_runner register_sweep(CLI::App& app) {
  auto opt = std::make_shared<sweep_options>();
  auto* sub = app.add_subcommand("sweep", "Solve every point of a sweep file into an HDF5 cost table");
  // (A missing sweep file is a config error, exit 65, as for solve: load_sweep_file says so.)
  sub->add_option("file", opt->file, "sweep file (YAML)")->required();
  sub->add_option("--threads", opt->threads, "OpenMP threads (default: all cores)")->check(CLI::PositiveNumber);
  sub->add_option("--out", opt->out, "output HDF5 file (default: the sweep file's output)");
  auto* resume = sub->add_flag("--resume", opt->resume, "complete an interrupted run from its journal");
  sub->add_flag("--retry-failed", opt->retry_failed, "with --resume: solve failed rows again")->needs(resume);
  sub->add_flag("--allow-version-change", opt->allow_version_change,
                "with --resume: accept a journal or table written by another roeopt version or commit")
      ->needs(resume);
  sub->add_flag("--force", opt->force,
                "solve again over an existing table or journal of the output (refused without it, exit 2)")
      ->excludes(resume);
  sub->add_flag("--dry-run", opt->dry_run, "validate and expand every point, print the plan, solve nothing");
  sub->add_option("--shard", opt->shard, "solve only shard K of N (1-based), e.g. 2/8");
  sub->add_option("--truth", opt->truth_model,
                  "fly every converged point in nonlinear dynamics: two-body or j2 (adds truth_terminal_error_m)");
  sub->add_flag("--refine", opt->refine,
                "with --truth: refine every point until it lands (adds truth_refine_iterations, "
                "truth_delta_v_change_mps)");
  sub->add_option("--progress", opt->progress, "progress on stderr")
      ->check(CLI::IsMember({"auto", "bar", "log", "none"}));
  return [opt] { return run_sweep(*opt); };
}

command_runner register_merge(CLI::App& app) {
  auto out = std::make_shared<std::string>();
  auto shards = std::make_shared<std::vector<std::string>>();
  auto* sub = app.add_subcommand("merge", "Join the shard files of one sweep (each point exactly once)");
  sub->add_option("out", *out, "merged HDF5 file")->required();
  // (A missing shard is an unreadable table, exit 74, as for inspect: merge_tables says so.)
  sub->add_option("shards", *shards, "shard files")->required();
  return [out, shards] { return run_merge(*out, *shards); };
}

command_runner register_inspect(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  auto* sub = app.add_subcommand("inspect", "Summarise a sweep result file");
  sub->add_option("file", *path, "sweep HDF5 file")->required();
  return [path] { return run_inspect(*path); };
}

}  // namespace roeopt::app
