#pragma once
// The solve config file (a contract): decoding, strict validation, overrides.
// yaml-cpp stays behind this header (pimpl); nothing outside src/io includes it.
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/utc_time.hpp"
#include "dynamics/eclipse.hpp"
#include "ocp/problem.hpp"
#include "solve/operations_report.hpp"
#include "solve/safety_report.hpp"
#include "solve/solver.hpp"
#include "solve/truth_report.hpp"

namespace roeopt {

// A config rejected for a reason the user can fix. what() reads
// "FILE:LINE: key 'a.b.c': RULE" (line 0 when unknown), or "FLAG: key 'a.b.c': RULE"
// for a value a command-line flag set (FILE "--set", "--truth", ...: no line).
class config_error : public std::runtime_error {
 public:
  config_error(std::string file, int line, std::string key, std::string rule);
  const std::string& file() const { return m_file; }
  int line() const { return m_line; }
  const std::string& key() const { return m_key; }
  const std::string& rule() const { return m_rule; }

 private:
  std::string m_file, m_key, m_rule;
  int m_line;
};

struct output_options {
  int trajectory_samples = 1441;  // uniform samples of the stored trajectory, >= 2
  double oem_step_s = 60;         // step of the --oem ephemeris [s], > 0, at most 1e6 lines a transfer
};

// The chief's elements as configured (km, deg). The planner models use a, e, i, omega and
// theta0 = omega + M (model.md sec. 3, 10); the truth check uses all six (sec. 9).
struct chief_record {
  double semi_major_axis_km = 0, eccentricity = 0, inclination_deg = 0, raan_deg = 0, arg_perigee_deg = 0,
         mean_anomaly_deg = 0;
};

struct case_config {
  transfer_problem problem;
  solver_options solver;
  output_options output;
  chief_record chief;
  std::optional<costate_guess> guess;  // optional `guess:` block
  truth_options truth;                 // optional `truth:` block (model.md sec. 9)
  safety_options safety;               // optional `safety:` block (solve/passive_safety.hpp)
  operations_options operations;       // optional `operations:` block (solve/burn_constraints.hpp)
  std::optional<utc_time> epoch;       // optional `epoch`: the UTC of t = 0
  // `eclipse:` the shadow along the chief's orbit over [0, tf] (model none: no shadow,
  // and problem.availability stays null); its availability is problem.availability.
  eclipse_timeline eclipse;
  std::string source_name;    // file the config came from
  std::string resolved_yaml;  // the whole config with every default filled in
};

// A parsed config that can still be edited by key path before it is decoded.
// Whether a resolved config carries resolved_yaml (config_document::resolve).
enum class config_text { written, skipped };

class config_document {
 public:
  static config_document load_file(const std::string& path);
  static config_document parse(const std::string& text, const std::string& source_name);

  // Override one value; key_path like "maneuver.roe_final_m[1]"; the value is YAML text.
  // `origin` names where the value came from (a flag such as "--set" or "--truth", or
  // a sweep file): errors about the key, now or at resolve(), cite it, line 0. Throws
  // config_error for an unknown path or a malformed value.
  void set(const std::string& key_path, const std::string& value_yaml, const std::string& origin = "--set");
  // `--set key.path=value` (or another origin's key.path=value)
  void apply_override(const std::string& assignment, const std::string& origin = "--set");
  // Decode and validate; throws config_error. With config_text::skipped, resolved_yaml
  // is left empty: a sweep point's validation and solve never read it, and writing it is
  // a tenth of a point's config.
  case_config resolve(config_text text = config_text::written) const;

 private:
  struct impl;
  std::shared_ptr<impl> m_impl;
};

// Bounds on every YAML input (config, sweep file, a sweep's base), checked before
// yaml-cpp sees the text: yaml-cpp recurses once per nesting level, and it shares an
// aliased node where YAML::Clone (config_document::set) and a decoder walking it would
// copy it each time (an alias bomb: 10 aliases of 10 aliases ... is 10^9 nodes).
constexpr std::size_t max_yaml_bytes = std::size_t{1} << 20;  // 1 MiB; the shipped files are < 2 KiB
constexpr int max_yaml_depth = 32;                            // a config needs 3 levels, a sweep file 7
// Throws config_error naming `source_name` (and the line) for text longer than
// max_yaml_bytes, nested deeper than max_yaml_depth (block indentation, "- " and "? "
// entries, flow brackets), or holding an alias (*name).
void check_yaml_text(const std::string& text, const std::string& source_name);
// The text of a YAML file of at most max_yaml_bytes (a larger file is refused by its
// size before it is read, and no more than the limit is ever read); throws config_error
// naming `path`.
std::string read_yaml_file(const std::string& path);

// An assignment key.path=value and the flag it came from ("--truth", "--refine").
struct flag_assignment {
  std::string flag;
  std::string assignment;
};

// The shadow a result was planned in: its own (eclipse.shadow_of deputy: along its
// planned deputy path) or the config's, along the chief's orbit.
inline const eclipse_timeline& planned_eclipse(const case_config& config, const solve_result& result) {
  return result.planned_shadow ? *result.planned_shadow : config.eclipse;
}

// What `roeopt solve` and the Python module's roeopt.solve run on a config, so that both
// answer alike: the solve under the config's operations constraints, its truth flight
// (refined when asked), the passive-safety figures and, where the thrust is restricted
// (an eclipse), the unrestricted reference delta-v. std::invalid_argument for a problem
// the decoder should have refused.
solve_result solve_case(const case_config& config);

// result.delta_v_unrestricted_mps (the JSON's delta_v_without_eclipse_mps, the sweep
// table's column): where the config has an eclipse, the delta-v of the same transfer with
// the whole thrust available. A shadow on the transfer costs one more solve, cold (a warm
// start from the eclipse answer was measured slower: on sweeps/eclipse-raan.yaml 0.39 s
// against 0.34 s); with `at_solved_isp` (a sweep's optimal_isp) it is at the thrust and
// Isp the result was solved at (none where that trade failed). An eclipse that never
// falls on the transfer leaves the problem as it is: the result's own delta-v (when it
// converged). Without an eclipse: nothing (NaN).
void add_eclipse_free_reference(const case_config& config, bool at_solved_isp, solve_result& result);

// Convenience: load, apply `--set` overrides, then the flags' assignments, resolve.
case_config load_case_config(const std::string& path, const std::vector<std::string>& overrides = {},
                             const std::vector<flag_assignment>& flags = {});

}  // namespace roeopt
