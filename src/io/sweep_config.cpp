#include "io/sweep_config.hpp"
#include "io/text_util.hpp"
#include "io/yaml_reader.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "sweep/sweep_grid.hpp"

namespace roeopt {

namespace {

// n >= 2 values from start to stop, both included. Where start, stop and every step are
// decimals of at most 15 digits after the point (-100 .. 100 in 21: steps of 10; 0 .. 1
// in 11: tenths), each value is the nearest double to its decimal: an exact integer
// count of 10^-k, divided once by 10^k (both exact below 2^53), so that a value reads
// back as written (10, not 10.000000000000014, for xarray's .sel). Otherwise
// start + (stop - start) i / (n - 1), the product before the division.
std::vector<double> linear_points(double start, double stop, std::size_t n) {
  std::vector<double> out(n);
  const auto last = static_cast<double>(n - 1);
  for (int k = 0; k <= 15; ++k) {
    const double scale = std::pow(10.0, k);
    const double s = std::round(start * scale), e = std::round(stop * scale);
    if (!(std::abs(s) < 0x1p53 && std::abs(e) < 0x1p53) || s / scale != start || e / scale != stop) continue;
    const auto first = static_cast<long long>(s), span = static_cast<long long>(e) - static_cast<long long>(s);
    if (span % static_cast<long long>(n - 1) != 0) continue;
    const long long step = span / static_cast<long long>(n - 1);
    for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<double>(first + step * static_cast<long long>(i)) / scale;
    return out;
  }
  for (std::size_t i = 0; i < n; ++i) out[i] = start + (stop - start) * static_cast<double>(i) / last;
  return out;
}

// n >= 2 values from start to stop (> 0), evenly spaced in log.
std::vector<double> log_points(double start, double stop, std::size_t n) {
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double f = static_cast<double>(i) / static_cast<double>(n - 1);
    out[i] = std::exp(std::log(start) + f * (std::log(stop) - std::log(start)));
  }
  return out;
}

// Axis values of all parameters together: each is held as a double and written out in the
// resolved sweep (about 25 bytes a value), so this bounds both before any is made.
constexpr std::size_t max_axis_values = 1'000'000;

const char* const shortcut_da = "delta_a_m";
const char* const shortcut_dl = "delta_dlambda_m";
// Days added to the base config's epoch (the Sun's season and the shadow's beta angle).
const char* const shortcut_epoch = "epoch_offset_days";
const char* const key_initial = "maneuver.roe_initial_m";
const char* const key_final = "maneuver.roe_final_m";

// "a, b and c".
std::string join_and(const std::vector<std::string>& words) {
  std::string out;
  for (std::size_t i = 0; i < words.size(); ++i)
    out += (i == 0 ? "" : i + 1 == words.size() ? " and " : ", ") + words[i];
  return out;
}

// The config key paths a parameter writes.
std::vector<std::string> targets_of(const std::string& name) {
  if (name == shortcut_da) return {std::string(key_initial) + "[0]", std::string(key_final) + "[0]"};
  if (name == shortcut_dl) return {std::string(key_final) + "[1]"};
  if (name == shortcut_epoch) return {"epoch"};
  return {name};
}

// The sweep file's rules, on the config's yaml_reader.
class decoder : public yaml_reader {
 public:
  explicit decoder(std::string file) : yaml_reader(std::move(file), "the sweep file") {}

  // A mapping whose keys are all in `allowed`, none twice.
  std::map<std::string, YAML::Node> mapping(const YAML::Node& node, const std::string& key,
                                            const std::vector<std::string>& allowed) const {
    std::map<std::string, YAML::Node> members;
    for (const auto& [name, entry] : entries(node, key, allowed)) members.emplace(name, entry.value);
    return members;
  }

  std::string text(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar() || node.Scalar().empty()) fail(key, node, "must be a non-empty string");
    return node.Scalar();
  }

  double number(const YAML::Node& node, const std::string& key) const { return yaml_reader::number(node, node, key); }
  long long integer(const YAML::Node& node, const std::string& key) const {
    return yaml_reader::integer(node, node, key);
  }

  // `values_left`: of max_axis_values, what the axes before this one left.
  sweep_parameter parameter(const YAML::Node& node, const std::string& key, std::size_t& values_left) const {
    const auto take = [&](std::size_t count, const YAML::Node& at, const std::string& at_key) {
      if (count > values_left)
        fail(at_key, at,
             "the axes would hold more than " + std::to_string(max_axis_values) + " values in all (the limit)");
      values_left -= count;
    };
    const auto members = mapping(node, key, {"name", "values", "linspace", "logspace"});
    if (!members.count("name")) fail(key + ".name", node, "missing required key (every axis needs a name)");
    sweep_parameter parameter;
    parameter.name = text(members.at("name"), key + ".name");
    parameter.line = line_of(members.at("name"));
    parameter.units = units_of_key(parameter.name);
    const int kinds = static_cast<int>(members.count("values") + members.count("linspace") + members.count("logspace"));
    if (kinds != 1)
      fail(key, node,
           std::string(kinds == 0 ? "needs" : "has more than") +
               " one of values, linspace, logspace (exactly one is required)");
    if (members.count("values")) {
      const auto& list = members.at("values");
      if (!list.IsSequence() || list.size() == 0) fail(key + ".values", list, "must be a non-empty list of numbers");
      take(list.size(), list, key + ".values");
      for (std::size_t i = 0; i < list.size(); ++i)
        parameter.values.push_back(number(list[i], key + ".values[" + std::to_string(i) + "]"));
      return parameter;
    }
    const bool log = members.count("logspace") != 0;
    const std::string kind = log ? "logspace" : "linspace";
    const auto& spec_node = members.at(kind);
    const std::string spec_key = key + "." + kind;
    const auto spec = mapping(spec_node, spec_key, {"start", "stop", "num"});
    for (const char* field : {"start", "stop", "num"})
      if (!spec.count(field))
        fail(spec_key + "." + field, spec_node, "missing required key (needs start, stop and num)");
    const double start = number(spec.at("start"), spec_key + ".start");
    const double stop = number(spec.at("stop"), spec_key + ".stop");
    const long long num = integer(spec.at("num"), spec_key + ".num");
    if (num < 2) fail(spec_key + ".num", spec.at("num"), "must be >= 2 (use values: [x] for a single value)");
    if (num > sweep::max_grid_points) fail(spec_key + ".num", spec.at("num"), "is unreasonably large");
    if (log && (start <= 0 || stop <= 0))
      fail(spec_key, spec_node, "start and stop must be > 0: they are the end values, not exponents");
    const auto n = static_cast<std::size_t>(num);
    take(n, spec.at("num"), spec_key + ".num");
    parameter.values = log ? log_points(start, stop, n) : linear_points(start, stop, n);
    // Both ends exactly as written, whatever the rounding in between.
    parameter.values.front() = start;
    parameter.values.back() = stop;
    return parameter;
  }

  // One dimension of the product: a plain axis or a zip block.
  sweep_dimension dimension(const YAML::Node& node, const std::string& key, std::size_t& values_left) const {
    sweep_dimension dimension;
    if (!(node.IsMap() && node["zip"])) {
      dimension.parameters.push_back(parameter(node, key, values_left));
      return dimension;
    }
    const auto zip_members = mapping(node, key, {"zip"});
    const auto& list = zip_members.at("zip");
    if (!list.IsSequence() || list.size() < 2)
      fail(key + ".zip", list, "must be a list of at least two axes that move together");
    for (std::size_t z = 0; z < list.size(); ++z)
      dimension.parameters.push_back(parameter(list[z], key + ".zip[" + std::to_string(z) + "]", values_left));
    for (std::size_t z = 1; z < list.size(); ++z)
      if (dimension.parameters[z].values.size() != dimension.parameters[0].values.size())
        fail(key + ".zip[" + std::to_string(z) + "]", list[z],
             "has " + std::to_string(dimension.parameters[z].values.size()) + " values but '" +
                 dimension.parameters[0].name + "' has " + std::to_string(dimension.parameters[0].values.size()) +
                 ": zipped axes need the same length");
    return dimension;
  }

  // Each config value swept by one axis at most (`target_owner`: config key path -> axis name).
  void check_targets(const sweep_dimension& dimension, const std::string& key,
                     std::map<std::string, std::string>& target_owner) const {
    for (std::size_t z = 0; z < dimension.parameters.size(); ++z) {
      const auto& parameter = dimension.parameters[z];
      const std::string name_key =
          (dimension.parameters.size() > 1 ? key + ".zip[" + std::to_string(z) + "]" : key) + ".name";
      if (parameter.name.find('/') != std::string::npos)
        fail_at_line(name_key, parameter.line, "axis names cannot contain '/'");
      for (const auto& target : targets_of(parameter.name)) {
        const auto [it, fresh] = target_owner.emplace(target, parameter.name);
        if (!fresh)
          fail_at_line(name_key, parameter.line,
                       "'" + parameter.name + "' sets " + target + ", which '" + it->second +
                           "' already sets: each config value may be swept by one axis only");
      }
      // A whole list and one of its elements would fight over the same value.
      for (const char* vector_key : {key_initial, key_final})
        if (parameter.name == vector_key)
          fail_at_line(name_key, parameter.line, "an axis sweeps one number: use " + std::string(vector_key) + "[i]");
    }
  }

  std::vector<sweep_dimension> axes(const YAML::Node& axes) const {
    if (!axes.IsSequence() || axes.size() == 0) fail("axes", axes, "must be a non-empty list of axes");
    std::vector<sweep_dimension> dimensions;
    std::map<std::string, std::string> target_owner;
    std::size_t values_left = max_axis_values;
    for (std::size_t a = 0; a < axes.size(); ++a) {
      const std::string key = "axes[" + std::to_string(a) + "]";
      dimensions.push_back(dimension(axes[a], key, values_left));
      check_targets(dimensions.back(), key, target_owner);
    }
    // The same name twice would give two columns of one name.
    std::set<std::string> names;
    for (const auto& d : dimensions)
      for (const auto& p : d.parameters)
        if (!names.insert(p.name).second) fail_at_line("axes", p.line, "axis '" + p.name + "' is given twice");
    std::int64_t total = 1;
    for (const auto& d : dimensions) {
      if (static_cast<std::int64_t>(d.size()) > sweep::max_grid_points / total)
        fail("axes", axes, "the grid has more than 1e8 points");
      total *= static_cast<std::int64_t>(d.size());
    }
    return dimensions;
  }
};

// %.17g, not the shortest form: the points' override texts feed the sweep hash, which
// resumed journals are checked against.
constexpr int override_digits = 17;

std::string hash_hex(const std::string& a, const std::string& b) {
  std::uint64_t h = 14695981039346656037ull;
  const auto feed = [&h](const std::string& s) {
    for (unsigned char c : s) {
      h ^= c;
      h *= 1099511628211ull;
    }
  };
  feed(a);
  feed(std::string(1, '\0'));
  feed(b);
  char buffer[20];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(h));
  return buffer;
}

void emit_parameter(YAML::Emitter& out, const sweep_parameter& parameter) {
  out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << parameter.name;
  out << YAML::Key << "values" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (double v : parameter.values) out << v;
  out << YAML::EndSeq << YAML::EndMap;
}

// The sweep in canonical form: every axis as an explicit value list, the base as written,
// no output path.
std::string resolved_sweep_yaml(const sweep_definition& sweep, const std::string& base_written) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap << YAML::Key << "base" << YAML::Value << base_written;
  if (!sweep.description.empty()) out << YAML::Key << "description" << YAML::Value << sweep.description;
  if (sweep.optimal_isp) out << YAML::Key << "optimal_isp" << YAML::Value << true;
  if (sweep.eclipse_free_reference) out << YAML::Key << "eclipse_free_reference" << YAML::Value << true;
  out << YAML::Key << "axes" << YAML::Value << YAML::BeginSeq;
  for (const auto& d : sweep.dimensions) {
    if (d.parameters.size() == 1) {
      emit_parameter(out, d.parameters[0]);
      continue;
    }
    out << YAML::BeginMap << YAML::Key << "zip" << YAML::Value << YAML::BeginSeq;
    for (const auto& p : d.parameters) emit_parameter(out, p);
    out << YAML::EndSeq << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::string read_text(const std::string& path, const std::string& what, const std::string& referrer, int line,
                      const std::string& key) {
  if (!std::ifstream(path, std::ios::binary))
    throw config_error(referrer, line, key, "cannot open " + what + " '" + path + "'");
  return read_yaml_file(path);  // at most max_yaml_bytes, or config_error naming `path`
}

}  // namespace

std::string units_of_key(const std::string& key) {
  std::string name = key;
  if (const auto bracket = name.find('['); bracket != std::string::npos) name.erase(bracket);
  static const std::vector<std::pair<std::string, std::string>> suffixes = {
      {"_mps2", "m/s^2"}, {"_mps", "m/s"}, {"_km", "km"}, {"_kg", "kg"}, {"_deg", "deg"},
      {"_rad", "rad"},    {"_N", "N"},     {"_s", "s"},   {"_m", "m"}};
  for (const auto& [suffix, units] : suffixes)
    if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
      return units;
  return "1";
}

std::vector<std::size_t> sweep_definition::shape() const {
  std::vector<std::size_t> sizes;
  for (const auto& d : dimensions) sizes.push_back(d.size());
  return sizes;
}

std::int64_t sweep_definition::size() const {
  std::int64_t n = 1;
  for (const auto& d : dimensions) n *= static_cast<std::int64_t>(d.size());
  return n;
}

std::vector<const sweep_parameter*> sweep_definition::parameters() const {
  std::vector<const sweep_parameter*> all;
  for (const auto& d : dimensions)
    for (const auto& p : d.parameters) all.push_back(&p);
  return all;
}

const std::vector<sweep_key_spec>& sweep_file_keys() {
  static const std::vector<sweep_key_spec> keys = {
      {"base", true, "the solve config of every point, its path relative to the sweep file"},
      {"axes", true,
       "a non-empty list of axes (`name` and one of `values`, `linspace`, `logspace`) and `zip` blocks of two or "
       "more axes moving together; the grid is their Cartesian product, the last axis fastest"},
      {"output", false, "the HDF5 table, its path relative to the sweep file; needed unless `--out` is given"},
      {"description", false, "free text, stored with the results"},
      {"optimal_isp", false,
       "true: each point at the Isp that maximises its payload at its power (as `roeopt isp-trade`; the table's "
       "`isp_s`, `thrust_N` and `payload_kg` are the optimum's); every point needs `deputy.power_W`"},
      {"eclipse_free_reference", false,
       "true: each point of a base config with an `eclipse:` is also solved with the whole thrust available, "
       "filling the table's `delta_v_without_eclipse_mps` (one more cold solve a shadowed point); the base config "
       "needs an eclipse"},
  };
  return keys;
}

sweep_definition load_sweep_file(const std::string& path) {
  return parse_sweep(read_text(path, "sweep file", path, 0, ""), path);
}

namespace {

// parse_sweep, with the base config's text given (a table's stored base) or read from
// the base file.
sweep_definition parse_sweep_with_base(const std::string& text, const std::string& source_path,
                                       const std::string* stored_base) {
  const decoder in(source_path);
  const YAML::Node root = load_yaml(text, source_path);
  if (!root.IsDefined() || root.IsNull()) in.fail_at_line("", 1, "the sweep file is empty");
  if (!root.IsMap()) in.fail("", root, "the sweep file must be a map with keys base, axes, output");
  std::vector<std::string> names, required;
  for (const auto& key : sweep_file_keys()) {
    names.emplace_back(key.name);
    if (key.required) required.emplace_back(key.name);
  }
  const auto members = in.mapping(root, "", names);
  for (const auto& name : required)
    if (!members.count(name)) in.fail(name, root, "missing required key (a sweep needs " + join_and(required) + ")");

  sweep_definition sweep;
  sweep.source_path = source_path;
  const auto directory = std::filesystem::path(source_path).parent_path();
  const auto relative = [&directory](const std::string& p) {
    const std::filesystem::path given(p);
    return (given.is_absolute() ? given : directory / given).lexically_normal().string();
  };
  const std::string base_written = in.text(members.at("base"), "base");
  sweep.base_path = relative(base_written);
  // The error_code overload: a path the system refuses (too long, a bad component) is
  // the same "no such config file" as a missing one, never a filesystem exception
  // (found by the sweep_config fuzzer: a 4-KB base path).
  std::error_code status_error;
  if (stored_base) {
    sweep.base_text = *stored_base;
  } else {
    if (!std::filesystem::is_regular_file(sweep.base_path, status_error))
      in.fail("base", members.at("base"),
              "no such config file '" + sweep.base_path + "' (the path is relative to the sweep file" +
                  (status_error ? ": " + status_error.message() : std::string()) + ")");
    sweep.base_text = read_text(sweep.base_path, "base config", source_path, line_of(members.at("base")), "base");
  }
  if (members.count("output")) sweep.output_path = relative(in.text(members.at("output"), "output"));
  if (members.count("description")) sweep.description = in.text(members.at("description"), "description");
  // A true/false key of the sweep file: its value and its line.
  const auto flag = [&](const char* key, bool& value, int& line) {
    if (!members.count(key)) return;
    const YAML::Node& node = members.at(key);
    if (!node.IsScalar() || node.Tag() == "!" || !YAML::convert<bool>::decode(node, value))
      in.fail(key, node, "must be true or false");
    line = line_of(node);
  };
  flag("optimal_isp", sweep.optimal_isp, sweep.optimal_isp_line);
  flag("eclipse_free_reference", sweep.eclipse_free_reference, sweep.eclipse_free_reference_line);

  sweep.dimensions = in.axes(members.at("axes"));
  sweep.resolved_yaml = resolved_sweep_yaml(sweep, base_written);
  sweep.hash = hash_hex(sweep.resolved_yaml, sweep.base_text);
  return sweep;
}

}  // namespace

sweep_definition parse_sweep(const std::string& text, const std::string& source_path) {
  return parse_sweep_with_base(text, source_path, nullptr);
}

sweep_definition parse_stored_sweep(const std::string& sweep_yaml, const std::string& base_yaml,
                                    const std::string& source_name) {
  return parse_sweep_with_base(sweep_yaml, source_name, &base_yaml);
}

void override_base(sweep_definition& sweep, const std::vector<flag_assignment>& assignments) {
  if (assignments.empty()) return;
  config_document doc = config_document::parse(sweep.base_text, sweep.base_path);
  for (const auto& [flag, assignment] : assignments) doc.apply_override(assignment, flag);
  // The resolved text holds every value, the overrides included, and re-parses to the
  // same case: it becomes the stored base, and the hash changes with it.
  sweep.base_text = doc.resolve().resolved_yaml;
  sweep.hash = hash_hex(sweep.resolved_yaml, sweep.base_text);
}

sweep_expander::sweep_expander(const sweep_definition& sweep) : m_sweep(sweep) {
  m_base = config_document::parse(sweep.base_text, sweep.base_path).resolve();
  sweep::sweep_grid grid(sweep.shape());
  for (std::size_t d = 0; d < sweep.dimensions.size(); ++d) {
    m_strides.push_back(grid.stride(d));
    for (const auto& p : sweep.dimensions[d].parameters) {
      if (p.name == std::string(key_initial) + "[1]") m_initial_dlambda_param = static_cast<int>(m_dimension_of.size());
      m_dimension_of.push_back(d);
    }
  }
}

std::vector<double> sweep_expander::values_at(std::int64_t id) const {
  if (id < 0 || id >= m_sweep.size()) throw std::out_of_range("sweep point id out of range");
  std::vector<double> values;
  for (std::size_t d = 0; d < m_sweep.dimensions.size(); ++d) {
    const auto& dimension = m_sweep.dimensions[d];
    const auto i = static_cast<std::size_t>((id / static_cast<std::int64_t>(m_strides[d])) %
                                            static_cast<std::int64_t>(dimension.size()));
    for (const auto& p : dimension.parameters) values.push_back(p.values[i]);
  }
  return values;
}

case_config sweep_expander::point_config(std::int64_t id, config_text text) const {
  const auto values = values_at(id);
  const auto parameters = m_sweep.parameters();
  std::string where = "point " + std::to_string(id) + " (";
  for (std::size_t p = 0; p < parameters.size(); ++p)
    where += (p ? ", " : "") + parameters[p]->name + " = " + format_significant(values[p], override_digits);
  where += ")";
  // An error about a key an axis set is the axis's, at its line; any other (a base
  // config error the point's values bring out) keeps its own location.
  const auto located = [&](std::size_t p, const config_error& e) {
    const bool axis_key = e.file() == m_sweep.source_path && e.line() == 0;
    const std::string detail =
        axis_key ? (e.key() == parameters[p]->name ? "" : "key '" + e.key() + "': ") + e.rule() : e.what();
    return config_error(m_sweep.source_path, parameters[p]->line, parameters[p]->name, where + ": " + detail);
  };

  // A parsed base from the pool (parsed now if none is free), handed back on every way out.
  struct pooled {
    const sweep_expander& owner;
    config_document base;
    ~pooled() {
      const std::lock_guard<std::mutex> lock(owner.m_pool_mutex);
      owner.m_pool.push_back(std::move(base));
    }
  };
  const pooled source{*this, [&] {
                        {
                          const std::lock_guard<std::mutex> lock(m_pool_mutex);
                          if (!m_pool.empty()) {
                            config_document base = std::move(m_pool.back());
                            m_pool.pop_back();
                            return base;
                          }
                        }
                        return config_document::parse(m_sweep.base_text, m_sweep.base_path);
                      }()};
  // A copy shares the parsed tree; the first set() gives `document` a clone of its own.
  // Without parameters nothing would be cloned: then decode a fresh parse, as the pooled
  // base must stay unchanged.
  config_document document =
      parameters.empty() ? config_document::parse(m_sweep.base_text, m_sweep.base_path) : source.base;
  for (std::size_t p = 0; p < parameters.size(); ++p) {
    const auto& name = parameters[p]->name;
    std::string value = format_significant(values[p], override_digits);
    if (name == shortcut_dl) {
      const double initial = m_initial_dlambda_param >= 0 ? values[static_cast<std::size_t>(m_initial_dlambda_param)]
                                                          : m_base.problem.roe_initial_m[1];
      value = format_significant(initial + values[p], override_digits);
    }
    if (name == shortcut_epoch) {
      if (!m_base.epoch)
        throw located(p, config_error(m_sweep.base_path, 0, "epoch",
                                      "the axis epoch_offset_days needs an epoch in the base config"));
      value = m_base.epoch->plus_seconds(values[p] * 86400.0).iso8601(3);
    }
    try {
      for (const auto& target : targets_of(name)) document.set(target, value, m_sweep.source_path);
    } catch (const config_error& e) {
      throw located(p, e);
    }
  }
  try {
    auto config = document.resolve(text);
    config.source_name = m_sweep.source_path + " " + where;
    if (m_sweep.optimal_isp && !config.problem.power)
      throw config_error(m_sweep.source_path, m_sweep.optimal_isp_line, "optimal_isp",
                         where +
                             ": an optimal Isp needs a power supply: give deputy.power_W and deputy.efficiency "
                             "in the base config or by an axis");
    // The Isp search solves the unconstrained transfer: under operations constraints its
    // optimum would be silently wrong.
    if (m_sweep.optimal_isp && config.operations.enabled)
      throw config_error(m_sweep.source_path, m_sweep.optimal_isp_line, "optimal_isp",
                         where +
                             ": the optimal-Isp search does not take an operations: block (burn constraints); "
                             "sweep deputy.isp_s as an axis instead");
    if (m_sweep.eclipse_free_reference && config.eclipse.model == eclipse_model::none)
      throw config_error(m_sweep.source_path, m_sweep.eclipse_free_reference_line, "eclipse_free_reference",
                         where +
                             ": an eclipse-free reference needs an eclipse: give eclipse.model in the base "
                             "config or by an axis");
    return config;
  } catch (const config_error& e) {
    // Blame the axis that wrote the offending key, else the first axis.
    for (std::size_t p = 0; p < parameters.size(); ++p)
      for (const auto& target : targets_of(parameters[p]->name))
        if (e.key() == target || target.rfind(e.key(), 0) == 0 || e.key().rfind(target, 0) == 0) throw located(p, e);
    throw located(0, e);
  }
}

}  // namespace roeopt
