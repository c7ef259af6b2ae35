#include "io/config_decoder.hpp"
#include "io/config_schema.hpp"
#include "io/text_util.hpp"
#include "io/yaml_reader.hpp"

#include <charconv>
#include <cmath>
#include <limits>
#include <map>

#include "core/constants.hpp"

namespace roeopt {

namespace {

using section_map = std::map<std::string, yaml_entry>;

class decoder {
 public:
  explicit decoder(const document_state& doc) : m_doc(doc), m_in(doc.source_name, "the config", &doc.overridden) {}

  decoded_config decode();

 private:
  // Checks that `node` is a map without duplicate or unknown keys; returns its entries.
  section_map read_map(const YAML::Node& node, const std::string& path, const std::vector<std::string>& allowed) const {
    if (!node.IsDefined() || node.IsNull()) return {};  // `solver:` with nothing is an empty section
    return m_in.entries(node, path, allowed, section_of_key);
  }

  // Where to point for a bad value: the value itself, or its key when the value is empty
  // (an empty value's mark is the next token's, often on the next line).
  static const YAML::Node& anchor(const yaml_entry& e) {
    return e.value.IsDefined() && !e.value.IsNull() ? e.value : e.key;
  }

  double number(const yaml_entry& e, const std::string& path) const { return m_in.number(e.value, anchor(e), path); }

  int integer(const yaml_entry& e, const std::string& path) const {
    const long long parsed = m_in.integer(e.value, e.key, path);
    if (parsed < std::numeric_limits<int>::min() || parsed > std::numeric_limits<int>::max())
      m_in.fail(path, e.value, "must be an integer (got " + describe(e.value) + ")");
    return static_cast<int>(parsed);
  }

  std::vector<double> number_list(const yaml_entry& e, const std::string& path) const {
    const YAML::Node& v = e.value;
    if (!v.IsSequence()) m_in.fail(path, anchor(e), "must be a list of numbers (got " + describe(v) + ")");
    std::vector<double> out;
    for (std::size_t i = 0; i < v.size(); ++i)
      out.push_back(number(yaml_entry{e.key, v[i]}, path + "[" + std::to_string(i) + "]"));
    return out;
  }

  std::string word(const yaml_entry& e, const std::string& path) const {
    const YAML::Node& v = e.value;
    if (!v.IsScalar()) m_in.fail(path, e.key, "must be a word (got " + describe(v) + ")");
    return v.Scalar();
  }

  [[noreturn]] void fail_at(const section_map& section, const std::string& name, const std::string& path,
                            const YAML::Node& anchor, const std::string& rule) const {
    auto it = section.find(name);
    m_in.fail(path, it != section.end() ? it->second.key : anchor, rule);
  }

  // Exactly one of alternative keys; returns the index of the one given. Two given are
  // refused at the later one's key, none at the first's path and the section's line.
  std::size_t exactly_one_of(const section_map& section, const std::string& prefix,
                             const std::vector<std::string>& names, const YAML::Node& anchor) const {
    std::string alternatives;
    for (std::size_t i = 0; i < names.size(); ++i)
      alternatives += (i == 0 ? "" : i + 1 == names.size() ? " and " : ", ") + prefix + "." + names[i];
    std::vector<std::size_t> given;
    for (std::size_t i = 0; i < names.size(); ++i)
      if (section.count(names[i])) given.push_back(i);
    if (given.size() > 1) {
      const std::string& first = names[given[0]];
      const std::string& second = names[given[1]];
      const std::string both =
          names.size() == 2 ? "both given" : prefix + "." + first + " and " + prefix + "." + second + " both given";
      fail_at(section, second, prefix + "." + second, anchor,
              "give exactly one of " + alternatives + " (" + both + ")");
    }
    if (given.empty()) m_in.fail(prefix + "." + names[0], anchor, "missing: give exactly one of " + alternatives);
    return given[0];
  }

  // Exactly one of two alternative keys; returns which one (true: the first).
  bool exactly_one(const section_map& section, const std::string& prefix, const std::string& first,
                   const std::string& second, const YAML::Node& anchor) const {
    return exactly_one_of(section, prefix, {first, second}, anchor) == 0;
  }

  // Key of a top-level section (for its line), or the root if the section is not given.
  YAML::Node section_key(const std::string& name) const {
    auto it = m_top.find(name);
    return it != m_top.end() ? it->second.key : m_doc.root;
  }

  section_map section_entries(const char* name) const {
    const section_spec& spec = *find_section(name);
    auto it = m_top.find(name);
    if (it == m_top.end()) return {};
    return read_map(it->second.value, name, key_names(spec));
  }

  const yaml_entry& require_key(const section_map& section, const std::string& section_name,
                                const std::string& name) const {
    auto it = section.find(name);
    if (it == section.end()) m_in.fail(section_name + "." + name, section_key(section_name), "missing required key");
    return it->second;
  }

  double optional_number(const section_map& section, const std::string& path, const std::string& name,
                         double fallback) const {
    auto it = section.find(name);
    return it == section.end() ? fallback : number(it->second, path + "." + name);
  }

  double chief_axis_m(const section_map& chief);
  void chief();
  void deputy();
  void maneuver_duration(const section_map& maneuver);
  void maneuver();
  void solver();
  void output();
  void guess();
  void model();
  void epoch();
  void eclipse();
  void truth();
  void safety();
  void operations();
  void check_truth_domain() const;

  const document_state& m_doc;
  yaml_reader m_in;
  section_map m_top;
  decoded_config m_out;
};

// The semi-major axis [m] from chief.semi_major_axis_km or chief.altitude_km.
double decoder::chief_axis_m(const section_map& chief) {
  config_as_written& written = m_out.written;
  written.altitude = !exactly_one(chief, "chief", "semi_major_axis_km", "altitude_km", section_key("chief"));
  if (!written.altitude) {
    const yaml_entry& e = chief.at("semi_major_axis_km");
    const double a_km = number(e, "chief.semi_major_axis_km");
    if (!(a_km > 0)) m_in.fail("chief.semi_major_axis_km", e.value, "must be positive (got " + e.value.Scalar() + ")");
    if (a_km * 1000.0 <= constants::earth_radius_m)
      m_in.fail("chief.semi_major_axis_km", e.value,
                "orbit below the Earth's surface: a = " + format_round_trip(a_km) + " km <= R_E = 6378.137 km");
    written.axis_km = a_km;
    return a_km * 1000.0;
  }
  const yaml_entry& e = chief.at("altitude_km");
  const double h_km = number(e, "chief.altitude_km");
  if (!(h_km > 0))
    m_in.fail("chief.altitude_km", e.value,
              "orbit below the Earth's surface: altitude must be positive (got " + e.value.Scalar() + ")");
  written.axis_km = h_km;
  return constants::earth_radius_m + h_km * 1000.0;
}

void decoder::chief() {
  const auto chief = section_entries("chief");
  const YAML::Node anchor = section_key("chief");
  const double a_m = chief_axis_m(chief);
  chief_record& record = m_out.config.chief;
  record.semi_major_axis_km = a_m / 1000.0;
  record.eccentricity = optional_number(chief, "chief", "eccentricity", 0.0);
  if (!(record.eccentricity >= 0 && record.eccentricity < 1))
    fail_at(chief, "eccentricity", "chief.eccentricity", anchor,
            "must be in [0, 1) (got " + format_round_trip(record.eccentricity) + ")");
  const double perigee_m = a_m * (1.0 - record.eccentricity);
  if (perigee_m <= constants::earth_radius_m)
    fail_at(chief, "eccentricity", "chief.eccentricity", anchor,
            "orbit below the Earth's surface: perigee radius a(1-e) = " + format_round_trip(perigee_m / 1000.0) +
                " km <= R_E = 6378.137 km");
  record.inclination_deg = optional_number(chief, "chief", "inclination_deg", 0.0);
  if (!(record.inclination_deg >= 0 && record.inclination_deg <= 180))
    fail_at(chief, "inclination_deg", "chief.inclination_deg", anchor,
            "must be in [0, 180] (got " + format_round_trip(record.inclination_deg) + ")");
  record.raan_deg = optional_number(chief, "chief", "raan_deg", 0.0);
  record.arg_perigee_deg = optional_number(chief, "chief", "arg_perigee_deg", 0.0);
  record.mean_anomaly_deg = optional_number(chief, "chief", "mean_anomaly_deg", 0.0);
  // theta = omega + M (model.md sec. 2). The Keplerian plant ignores e (near-circular,
  // sec. 3); the J2 plant and the truth check use the other elements too (sec. 9, 10).
  chief_orbit& orbit = m_out.config.problem.chief;
  orbit = chief_orbit::from_semi_major_axis(a_m, (record.arg_perigee_deg + record.mean_anomaly_deg) * constants::deg);
  orbit.eccentricity = record.eccentricity;
  orbit.inclination_rad = record.inclination_deg * constants::deg;
  orbit.raan_rad = record.raan_deg * constants::deg;
  orbit.arg_perigee_rad = record.arg_perigee_deg * constants::deg;
}

void decoder::deputy() {
  const auto deputy = section_entries("deputy");
  const YAML::Node anchor = section_key("deputy");
  // Positive (number() has already refused a non-finite value).
  auto positive = [&](const std::string& name) {
    const yaml_entry& e = require_key(deputy, "deputy", name);
    const double value = number(e, "deputy." + name);
    if (!(value > 0)) m_in.fail("deputy." + name, e.value, "must be positive (got " + e.value.Scalar() + ")");
    return value;
  };
  transfer_problem& problem = m_out.config.problem;
  problem.mass_kg = positive("mass_kg");
  m_out.written.isp_s = positive("isp_s");
  problem.exhaust_velocity_mps = m_out.written.isp_s * constants::g0;  // c = Isp g0 (model.md sec. 1)
  const std::size_t source = exactly_one_of(deputy, "deputy", {"thrust_N", "thrust_accel_mps2", "power_W"}, anchor);
  m_out.written.thrust_accel = source == 1;
  m_out.written.power = source == 2;
  if (source != 2) {
    for (const char* name : {"efficiency", "specific_mass_kg_per_W"})
      if (deputy.count(name))
        fail_at(deputy, name, std::string("deputy.") + name, anchor,
                "only with deputy.power_W (the thrust is given directly here)");
  }
  if (source == 0) {
    problem.thrust_N = positive("thrust_N");
  } else if (source == 1) {
    m_out.written.thrust_accel_mps2 = positive("thrust_accel_mps2");
    problem.thrust_N = m_out.written.thrust_accel_mps2 * problem.mass_kg;  // acceleration at the initial mass
  } else {
    power_supply power;
    power.power_W = positive("power_W");
    const yaml_entry& eta = require_key(deputy, "deputy", "efficiency");
    power.efficiency = number(eta, "deputy.efficiency");
    if (!(power.efficiency > 0 && power.efficiency <= 1))
      m_in.fail("deputy.efficiency", eta.value, "must be in (0, 1] (got " + eta.value.Scalar() + ")");
    if (auto it = deputy.find("specific_mass_kg_per_W"); it != deputy.end()) {
      power.specific_mass_kg_per_W = number(it->second, "deputy.specific_mass_kg_per_W");
      if (!(power.specific_mass_kg_per_W >= 0))
        m_in.fail("deputy.specific_mass_kg_per_W", it->second.value,
                  "must be non-negative (got " + it->second.value.Scalar() + ")");
    }
    // T = 2 eta_e P / c (thesis eq. 86): the solve sees only this thrust.
    problem.thrust_N = power.thrust_N(problem.exhaust_velocity_mps);
    problem.power = power;
  }
}

// The duration from maneuver.revolutions or maneuver.duration_s.
void decoder::maneuver_duration(const section_map& maneuver) {
  transfer_problem& problem = m_out.config.problem;
  m_out.written.revolutions = exactly_one(maneuver, "maneuver", "revolutions", "duration_s", section_key("maneuver"));
  const double n = problem.chief.mean_motion_rad_s;
  if (m_out.written.revolutions) {
    const yaml_entry& e = maneuver.at("revolutions");
    const double revs = number(e, "maneuver.revolutions");
    if (!(revs > 0)) m_in.fail("maneuver.revolutions", e.value, "must be positive (got " + e.value.Scalar() + ")");
    if (!(revs <= max_revolutions))
      m_in.fail("maneuver.revolutions", e.value,
                "must be at most " + format_round_trip(max_revolutions) + " (got " + e.value.Scalar() + ")");
    m_out.written.revolutions_value = revs;
    problem.duration_s = revs * constants::two_pi / n;  // tf = revolutions 2 pi / n
    return;
  }
  const yaml_entry& e = maneuver.at("duration_s");
  problem.duration_s = number(e, "maneuver.duration_s");
  if (!(problem.duration_s > 0))
    m_in.fail("maneuver.duration_s", e.value, "must be positive (got " + e.value.Scalar() + ")");
  if (!(problem.duration_s * n / constants::two_pi <= max_revolutions))
    m_in.fail("maneuver.duration_s", e.value,
              "must be at most " + format_round_trip(max_revolutions) + " chief revolutions (got " +
                  format_round_trip(problem.duration_s * n / constants::two_pi) + ")");
}

void decoder::maneuver() {
  const auto maneuver = section_entries("maneuver");
  maneuver_duration(maneuver);
  const yaml_entry& initial = require_key(maneuver, "maneuver", "roe_initial_m");
  const yaml_entry& final = require_key(maneuver, "maneuver", "roe_final_m");
  const auto x0 = number_list(initial, "maneuver.roe_initial_m");
  const auto xf = number_list(final, "maneuver.roe_final_m");
  if (x0.size() != 4 && x0.size() != 6)
    m_in.fail("maneuver.roe_initial_m", initial.value,
              "must have 4 (planar) or 6 (3D) entries (got " + std::to_string(x0.size()) + ")");
  if (xf.size() != 4 && xf.size() != 6)
    m_in.fail("maneuver.roe_final_m", final.value,
              "must have 4 (planar) or 6 (3D) entries (got " + std::to_string(xf.size()) + ")");
  if (x0.size() != xf.size())
    m_in.fail("maneuver.roe_final_m", final.value,
              "must have as many entries as maneuver.roe_initial_m (" + std::to_string(xf.size()) + " vs " +
                  std::to_string(x0.size()) + ")");
  transfer_problem& problem = m_out.config.problem;
  problem.dimension = static_cast<int>(x0.size());
  auto store = [](const std::vector<double>& values, vec6& target) {
    target = vec6::Zero();  // planar: out-of-plane entries stay zero
    for (std::size_t i = 0; i < values.size(); ++i) target[static_cast<Eigen::Index>(i)] = values[i];
  };
  store(x0, problem.roe_initial_m);
  store(xf, problem.roe_final_m);
}

// solver: every field of solver_options by its name
void decoder::solver() {
  const auto solver = section_entries("solver");
  solver_options& options = m_out.config.solver;
  for (const auto& option : solver_option_table()) {
    const auto it = solver.find(option.name);
    if (it == solver.end()) continue;
    const std::string key = std::string("solver.") + option.name;
    if (option.number) options.*option.number = number(it->second, key);
    if (option.integer) options.*option.integer = integer(it->second, key);
    if (option.method && !option.set_word(options, word(it->second, key)))
      m_in.fail(key, it->second.value, option.rule() + " (got " + describe(it->second.value) + ")");
  }
  const transfer_problem& problem = m_out.config.problem;
  try {
    options.validate();
    options.validate_sizes(problem.revolutions());
  } catch (const solver_option_error& error) {
    fail_at(solver, error.field(), "solver." + error.field(), section_key("solver"), error.rule());
  }
}

void decoder::output() {
  const auto output = section_entries("output");
  if (auto it = output.find("trajectory_samples"); it != output.end()) {
    const int samples = integer(it->second, "output.trajectory_samples");
    if (samples < 2 || samples > 10'000'000)
      m_in.fail("output.trajectory_samples", it->second.value,
                "must be between 2 and 10000000 (got " + it->second.value.Scalar() + ")");
    m_out.config.output.trajectory_samples = samples;
  }
  if (auto it = output.find("oem_step_s"); it != output.end()) {
    const double step = number(it->second, "output.oem_step_s");
    if (!(step > 0))
      m_in.fail("output.oem_step_s", it->second.value, "must be positive (got " + it->second.value.Scalar() + ")");
    // (the duration is decoded before the output section)
    if (m_out.config.problem.duration_s / step > 1e6)
      m_in.fail("output.oem_step_s", it->second.value,
                "gives more than 1e6 ephemeris lines over the transfer (got " + it->second.value.Scalar() + ")");
    m_out.config.output.oem_step_s = step;
  }
}

// guess: costates at t = 0 in the normalisation of model.md sec. 4
void decoder::guess() {
  if (!m_top.count("guess")) return;
  const auto guess = section_entries("guess");
  const yaml_entry& lambda = require_key(guess, "guess", "lambda0");
  const auto values = number_list(lambda, "guess.lambda0");
  const std::size_t dim = static_cast<std::size_t>(m_out.config.problem.dimension);
  if (values.size() != 6 && !(values.size() == 4 && dim == 4))
    m_in.fail("guess.lambda0", lambda.value,
              std::string("must have ") + (dim == 4 ? "4 or 6" : "6") + " entries for a " +
                  (dim == 4 ? "planar" : "3D") + " case (got " + std::to_string(values.size()) + ")");
  costate_guess g;
  g.lambda0 = vec6::Zero();
  for (std::size_t i = 0; i < values.size(); ++i) g.lambda0[static_cast<Eigen::Index>(i)] = values[i];
  m_out.written.lambda0_entries = values.size();
  g.lambda_m0 = optional_number(guess, "guess", "lambda_m0", 1.0);
  if (auto it = guess.find("reach_direction"); it != guess.end()) {
    const auto reach = number_list(it->second, "guess.reach_direction");
    if (reach.size() != 6)
      m_in.fail("guess.reach_direction", it->second.value,
                "must have 6 entries (got " + std::to_string(reach.size()) + ")");
    for (std::size_t i = 0; i < 6; ++i) g.reach_minimiser[static_cast<Eigen::Index>(i)] = reach[i];
    m_out.written.reach_direction = true;
  }
  m_out.config.guess = g;
}

// model: the planner's plant (model.md sec. 3 or 10)
void decoder::model() {
  transfer_problem& problem = m_out.config.problem;
  const YAML::Node model_anchor = section_key("model");
  if (auto it = m_top.find("model"); it != m_top.end()) {
    const std::string text = word(it->second, "model");
    const auto kind = planner_model_kind_from_string(text);
    if (!kind)
      m_in.fail("model", it->second.value,
                "must be keplerian, j2 or eccentric (got " + describe(it->second.value) + ")");
    problem.model = *kind;
  }
  if (problem.model == planner_model_kind::eccentric) {
    // The dex, dey rows of B respond to normal thrust through 1 / tan i when e > 0 (model.md
    // sec. 12): the quasi-nonsingular ROE are singular for an equatorial eccentric chief.
    // (e >= 1 and a perigee under the surface are refused with the chief.)
    if (!problem.planar() && problem.chief.eccentricity > 0 && std::sin(problem.chief.inclination_rad) < 1e-6)
      m_in.fail("chief.inclination_deg", model_anchor,
                "model eccentric: a 3D case on an equatorial chief with e > 0 is singular (the ROE's e-vector "
                "response to normal thrust carries 1 / tan i); use an inclined chief or a planar case");
    return;
  }
  if (problem.model != planner_model_kind::j2) return;
  // The first-order mean/osculating map (model.md sec. 11) is singular at the critical
  // inclination and, with e > 0, at an equatorial orbit; the J2 plant needs it for B.
  const double c2 = std::pow(std::cos(problem.chief.inclination_rad), 2);
  const double s = std::sin(problem.chief.inclination_rad);
  if (std::abs(1 - 5 * c2) < 1e-3)
    m_in.fail("chief.inclination_deg", model_anchor,
              "model j2: the mean/osculating map is singular at the critical inclination (63.43 or 116.57 deg)");
  if (s < 1e-6)
    m_in.fail("chief.inclination_deg", model_anchor,
              "model j2: the mean/osculating map is singular for an equatorial chief (i = 0 or 180 deg)");
}

// epoch: the UTC of t = 0, ISO 8601 with a zone (core/utc_time.hpp).
void decoder::epoch() {
  auto it = m_top.find("epoch");
  if (it == m_top.end()) return;
  const yaml_entry& e = it->second;
  if (!e.value.IsScalar() || e.value.Scalar().empty())
    m_in.fail("epoch", anchor(e),
              "must be an ISO 8601 UTC time such as 2027-03-20T12:00:00Z (got " + describe(e.value) + ")");
  try {
    m_out.config.epoch = parse_utc_time(e.value.Scalar());
  } catch (const std::invalid_argument& error) {
    m_in.fail("epoch", e.value, error.what());
  }
  m_out.written.epoch_text = e.value.Scalar();
}

// eclipse: {model: none | cylindrical | conical, shadow_of: chief | deputy}: the thrust is
// nu(t) T_max with nu the lit fraction along the chief's orbit (dynamics/eclipse.hpp), or
// along the planned deputy path (solve/deputy_shadow.hpp); needs the epoch (the Sun).
void decoder::eclipse() {
  if (!m_top.count("eclipse")) return;
  const auto section = section_entries("eclipse");
  const yaml_entry& model = require_key(section, "eclipse", "model");
  const auto kind = eclipse_model_from_string(word(model, "eclipse.model"));
  if (!kind)
    m_in.fail("eclipse.model", model.value, "must be none, cylindrical or conical (got " + describe(model.value) + ")");
  shadow_body shadow_of = shadow_body::chief;
  if (auto it = section.find("shadow_of"); it != section.end()) {
    const auto body = shadow_body_from_string(word(it->second, "eclipse.shadow_of"));
    if (!body)
      m_in.fail("eclipse.shadow_of", it->second.value,
                "must be chief or deputy (got " + describe(it->second.value) + ")");
    shadow_of = *body;
  }
  if (*kind == eclipse_model::none) return;
  if (!m_out.config.epoch)
    m_in.fail("eclipse.model", model.value,
              "eclipse model " + std::string(to_string(*kind)) +
                  " needs the top-level `epoch` (the UTC of t = 0, e.g. epoch: 2027-03-20T12:00:00Z) for the Sun");
  transfer_problem& problem = m_out.config.problem;
  m_out.config.eclipse =
      chief_eclipses(*kind, problem.chief, problem.model, m_out.config.epoch->julian_date(), problem.duration_s);
  problem.availability = std::make_shared<const thrust_availability>(m_out.config.eclipse.availability);
  m_out.config.truth.shadow = *kind;  // a truth flight takes the deputy's own shadow
  m_out.config.truth.epoch_julian_date = m_out.config.epoch->julian_date();
  m_out.config.truth.plan_shadow_of = shadow_of;  // and so does the plan with shadow_of deputy
  m_out.config.eclipse.shadow_of = shadow_of;
}

// truth: fly the answer in nonlinear dynamics (model.md sec. 9)
void decoder::truth() {
  if (!m_top.count("truth")) return;
  const auto truth = section_entries("truth");
  truth_options& t = m_out.config.truth;
  t.enabled = true;
  const yaml_entry& model = require_key(truth, "truth", "model");
  const auto kind = truth_model_from_string(word(model, "truth.model"));
  if (!kind) m_in.fail("truth.model", model.value, "must be two-body or j2 (got " + describe(model.value) + ")");
  t.model = *kind;
  if (auto it = truth.find("refine"); it != truth.end()) {
    const YAML::Node& v = it->second.value;
    bool value = false;
    if (!v.IsScalar() || v.Tag() == "!" || !YAML::convert<bool>::decode(v, value))
      m_in.fail("truth.refine", anchor(it->second), "must be true or false (got " + describe(v) + ")");
    t.refine = value;
  }
  if (auto it = truth.find("tolerance_m"); it != truth.end()) {
    t.tolerance_m = number(it->second, "truth.tolerance_m");
    if (!(t.tolerance_m > 0))
      m_in.fail("truth.tolerance_m", it->second.value, "must be positive (got " + it->second.value.Scalar() + ")");
  }
  if (auto it = truth.find("max_rounds"); it != truth.end()) {
    t.max_rounds = integer(it->second, "truth.max_rounds");
    if (t.max_rounds < 1 || t.max_rounds > 100)
      m_in.fail("truth.max_rounds", it->second.value, "must be in [1, 100] (got " + it->second.value.Scalar() + ")");
  }
  check_truth_domain();
}

// safety: the smallest radial-normal separation allowed along the transfer
// (solve/passive_safety.hpp)
void decoder::safety() {
  if (!m_top.count("safety")) return;
  const auto safety = section_entries("safety");
  const yaml_entry& distance = require_key(safety, "safety", "min_rn_distance_m");
  const double d = number(distance, "safety.min_rn_distance_m");
  if (!(d > 0))
    m_in.fail("safety.min_rn_distance_m", distance.value, "must be positive (got " + distance.value.Scalar() + ")");
  m_out.config.safety.min_rn_distance_m = d;
}

// operations: burn constraints (solve/burn_constraints.hpp)
void decoder::operations() {
  if (!m_top.count("operations")) return;
  // The deputy's own shadow moves with the plan (solve/deputy_shadow.hpp), which the
  // constrained solve changes after the shadow was taken: refused rather than answered
  // wrongly. A fixed nu (the chief's shadow) is handled where it cuts no burn a limit
  // binds on (solve/burn_constraints.hpp).
  if (m_out.config.eclipse.shadow_of == shadow_body::deputy)
    m_in.fail("operations", section_key("operations"),
              "burn constraints together with the deputy's own shadow (eclipse.shadow_of: deputy) are not supported: "
              "remove one of operations: and eclipse:, or use shadow_of: chief");
  const auto ops = section_entries("operations");
  operations_options& o = m_out.config.operations;
  o.enabled = true;
  const double tf = m_out.config.problem.duration_s;
  const auto non_negative = [&](const char* name, double& out) {
    auto it = ops.find(name);
    if (it == ops.end()) return;
    const std::string path = std::string("operations.") + name;
    out = number(it->second, path);
    if (!(out >= 0))
      m_in.fail(path, it->second.value, "must be zero or positive (got " + it->second.value.Scalar() + ")");
  };
  non_negative("min_burn_s", o.min_burn_s);
  non_negative("min_coast_s", o.min_coast_s);
  if (auto it = ops.find("min_burn_s"); it != ops.end() && o.min_burn_s > tf)
    m_in.fail("operations.min_burn_s", it->second.value,
              "must not exceed the transfer's duration " + format_round_trip(tf) + " s (got " +
                  it->second.value.Scalar() + ")");
  if (auto it = ops.find("min_coast_s"); it != ops.end() && o.min_coast_s >= tf)
    m_in.fail("operations.min_coast_s", it->second.value,
              "must be shorter than the transfer's duration " + format_round_trip(tf) + " s (got " +
                  it->second.value.Scalar() + ")");
  if (auto it = ops.find("max_burn_s"); it != ops.end()) {
    o.max_burn_s = number(it->second, "operations.max_burn_s");
    if (!(o.max_burn_s > o.min_burn_s))
      m_in.fail("operations.max_burn_s", it->second.value,
                "must be greater than operations.min_burn_s = " + format_round_trip(o.min_burn_s) + " s (got " +
                    it->second.value.Scalar() + ")");
  }
  if (auto it = ops.find("duty_cycle"); it != ops.end()) {
    const YAML::Node& node = it->second.value;
    if (!node.IsMap()) m_in.fail("operations.duty_cycle", anchor(it->second), "must be a map {window_s, max_on_s}");
    const auto duty = read_map(node, "operations.duty_cycle", {"window_s", "max_on_s"});
    duty_cycle_limit d;
    const yaml_entry& window = require_key(duty, "operations.duty_cycle", "window_s");
    const yaml_entry& budget = require_key(duty, "operations.duty_cycle", "max_on_s");
    d.window_s = number(window, "operations.duty_cycle.window_s");
    d.max_on_s = number(budget, "operations.duty_cycle.max_on_s");
    if (!(d.window_s > 0))
      m_in.fail("operations.duty_cycle.window_s", window.value, "must be positive (got " + window.value.Scalar() + ")");
    if (!(d.max_on_s > 0))
      m_in.fail("operations.duty_cycle.max_on_s", budget.value, "must be positive (got " + budget.value.Scalar() + ")");
    if (d.window_s < d.max_on_s)
      m_in.fail("operations.duty_cycle.window_s", window.value,
                "the window is shorter than its budget max_on_s = " + format_round_trip(d.max_on_s) + " s (got " +
                    window.value.Scalar() + ")");
    o.duty_cycle = d;
  }
}

// A truth flight needs the deputy's elements from the chief's and the ROE (model.md
// sec. 9): diy = a dOmega sin i is singular for an equatorial chief, so a 3D case there
// is refused rather than flown with NaNs.
void decoder::check_truth_domain() const {
  const transfer_problem& p = m_out.config.problem;
  const YAML::Node anchor = section_key("truth");
  if (!p.planar() && std::sin(p.chief.inclination_rad) < 1e-9)
    m_in.fail("truth", anchor,
              "a 3D case on an equatorial chief (i = 0 or 180 deg) cannot be flown: the ROE's diy = a dOmega sin i "
              "is singular there; use an inclined chief or a planar case");
  // The mean/osculating map of a J2 flight (model.md sec. 11) is singular there too.
  if (m_out.config.truth.model == truth_model::j2 && std::sin(p.chief.inclination_rad) < 1e-6)
    m_in.fail("truth.model", anchor,
              "j2 truth on an equatorial chief (i = 0 or 180 deg): the mean/osculating map is singular there; "
              "use two-body truth or an inclined chief");
}

decoded_config decoder::decode() {
  const YAML::Node& root = m_doc.root;
  if (!root.IsDefined() || root.IsNull()) m_in.fail_at_line("", 1, "the config is empty");
  if (!root.IsMap()) m_in.fail("", root, "the config must be a map with sections chief, deputy, maneuver");
  m_top = read_map(root, "", section_names());
  for (const auto& section : schema())
    if (section.required && !m_top.count(section.name))
      m_in.fail(section.name, root, std::string("missing required section '") + section.name + "'");
  m_out.config.source_name = m_doc.source_name;
  chief();
  deputy();
  maneuver();
  solver();
  output();
  guess();
  model();
  epoch();
  eclipse();
  truth();
  safety();
  operations();
  // A backstop: each rule of validate() is checked above, at its key and line (mass,
  // thrust, Isp, semi-major axis, duration, ROE); one reaching this point, without a key,
  // is a rule the decoder is missing.
  try {
    m_out.config.problem.validate();
  } catch (const std::invalid_argument& error) {
    m_in.fail_at_line("", 0, error.what());
  }
  return m_out;
}

}  // namespace

decoded_config decode_config(const document_state& doc) { return decoder(doc).decode(); }

}  // namespace roeopt
