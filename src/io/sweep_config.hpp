#pragma once
// The sweep file (a contract): strict decoding and validation, and the expansion
// of each grid point into a solve config by editing the base config by key path.
//
//   base: ../configs/rephasing-750km.yaml   # solve config, relative to this file
//   description: free text                  # optional
//   axes:                                   # Cartesian product, last axis fastest
//     - name: delta_a_m                     # a shortcut or any scalar config key path
//       values: [-200, -100, 0, 100, 200]   # exactly one of values / linspace / logspace
//     - name: delta_dlambda_m
//       linspace: {start: -12000, stop: 12000, num: 49}   # inclusive of both ends
//     - zip:                                # one dimension, parameters moving together
//         - name: deputy.thrust_N
//           logspace: {start: 0.01, stop: 0.2, num: 9}    # start/stop are VALUES (geomspace)
//         - name: solver.max_iterations
//           values: [80, 80, 60, 60, 40, 40, 40, 40, 40]
//   output: ../results/map.h5               # optional here if --out is given
//   optimal_isp: true                       # optional: each point at its payload-best Isp
//   eclipse_free_reference: true            # optional: each shadowed point also solved unshadowed
//
// Shortcuts: delta_a_m sets maneuver.roe_initial_m[0] and roe_final_m[0];
// delta_dlambda_m sets roe_final_m[1] = roe_initial_m[1] + value; epoch_offset_days sets
// epoch = the base's epoch + value days (the base needs an epoch).
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "io/case_config.hpp"

namespace roeopt {

struct sweep_parameter {
  std::string name;            // as written: a shortcut or a config key path
  std::vector<double> values;  // the expanded axis
  int line = 0;                // line of `name:` in the sweep file (1-based)
  std::string units;           // from the name's suffix (_m, _N, _s, ...), "1" if none
};

// One dimension of the product: a plain axis (one parameter) or a zip block.
struct sweep_dimension {
  std::vector<sweep_parameter> parameters;  // all of the same length
  std::size_t size() const { return parameters.front().values.size(); }
};

struct sweep_definition {
  std::string source_path;  // the sweep file as given
  std::string base_path;    // the base config, resolved against the sweep file's directory
  std::string base_text;    // its text, stored with the results
  std::string output_path;  // resolved against the sweep file's directory; "" if not given
  std::string description;
  // optimal_isp: true: each point is solved at the Isp that maximises its payload at its
  // power (solve/isp_trade.hpp, as `roeopt isp-trade`), not at deputy.isp_s; every point
  // needs deputy.power_W. 0: the line of the key (for a point without power).
  bool optimal_isp = false;
  int optimal_isp_line = 0;
  // eclipse_free_reference: true: each point of a base config with an eclipse is also
  // solved with the whole thrust available (the column delta_v_without_eclipse_mps): one
  // more cold solve a shadowed point, so off unless asked. The line of the key, or 0.
  bool eclipse_free_reference = false;
  int eclipse_free_reference_line = 0;
  std::vector<sweep_dimension> dimensions;
  // The sweep in canonical form (every axis as an explicit value list, base as written,
  // no output path): stored with the results and hashed for --resume.
  std::string resolved_yaml;
  // FNV-1a 64 of resolved_yaml and base_text, as 16 hex digits. Equal hashes mean the
  // same points with the same configs; the output path is left out so --out may change.
  std::string hash;

  std::vector<std::size_t> shape() const;
  std::int64_t size() const;
  std::vector<const sweep_parameter*> parameters() const;  // in file order
};

// A top-level key of the sweep file: the one table that validation checks against and
// the README's sweep-key table renders (a test keeps them equal).
struct sweep_key_spec {
  const char* name;
  bool required;
  const char* doc;  // one line
};
const std::vector<sweep_key_spec>& sweep_file_keys();  // in the README's order

// Throw config_error (FILE:LINE: key 'axes[1].linspace.num': RULE) for any bad input.
sweep_definition load_sweep_file(const std::string& path);
sweep_definition parse_sweep(const std::string& text, const std::string& source_path);
// The sweep a table stores (/config/sweep_yaml and /config/base_yaml): parsed as
// parse_sweep does, the base config's text taken as given instead of read from its file.
sweep_definition parse_stored_sweep(const std::string& sweep_yaml, const std::string& base_yaml,
                                    const std::string& source_name);

// Applies `key.path=value` assignments to the base config of every point (`roeopt sweep
// --truth MODEL --refine` are truth.model and truth.refine): the stored base becomes the
// base's resolved config with them, and the sweep's hash changes with it. Throws
// config_error naming the assignment's flag for a bad one.
void override_base(sweep_definition& sweep, const std::vector<flag_assignment>& assignments);

// "m" for names ending in _m, "N" for _N, ...; "1" when the name has no unit suffix.
std::string units_of_key(const std::string& key);

// Turns a point id into its solve config. point_config may be called from several
// threads at once; its result depends on the sweep and the id only.
class sweep_expander {
 public:
  // Parses the base config once; throws config_error if the base itself is invalid.
  explicit sweep_expander(const sweep_definition& sweep);
  sweep_expander(const sweep_expander&) = delete;
  sweep_expander& operator=(const sweep_expander&) = delete;

  const case_config& base() const { return m_base; }
  // Value of every parameter (file order) at point `id`.
  std::vector<double> values_at(std::int64_t id) const;
  // The resolved config of point `id`. Throws config_error located at the sweep file
  // line of the axis responsible, quoting the point and the config's own message. With
  // config_text::skipped its resolved_yaml is left empty (the validation pass and the
  // solve, which never read it).
  case_config point_config(std::int64_t id, config_text text = config_text::written) const;

 private:
  const sweep_definition& m_sweep;
  case_config m_base;
  std::vector<std::size_t> m_dimension_of;  // per parameter (file order)
  std::vector<std::size_t> m_strides;       // per dimension
  int m_initial_dlambda_param = -1;         // parameter setting maneuver.roe_initial_m[1], if any
  // Parsed base documents not in use (one per thread that has asked so far). Parsing the
  // base is half the cost of a point; config_document::set edits a clone, so a parsed
  // base serves any number of points unchanged. One thread at a time each: yaml-cpp does
  // not promise that concurrent reads of one tree are safe.
  mutable std::mutex m_pool_mutex;
  mutable std::vector<config_document> m_pool;
};

}  // namespace roeopt
