#include "dynamics/truth_propagation.hpp"

#include <algorithm>
#include <array>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/constants.hpp"
#include "core/enum_names.hpp"
#include "dynamics/j2_gravity.hpp"
#include "dynamics/mean_osculating.hpp"

namespace roeopt {

namespace {

// "two-body": the CLI's and the config's spelling (--truth two-body|j2).
constexpr auto truth_model_names =
    make_enum_names(std::pair{truth_model::two_body, "two-body"}, std::pair{truth_model::j2, "j2"});

}  // namespace

const char* to_string(truth_model model) { return truth_model_names.name(model); }
std::optional<truth_model> truth_model_from_string(const std::string& name) {
  if (name == "two_body") return truth_model::two_body;  // both spellings read
  return truth_model_names.parse(name);
}

namespace {

namespace odeint = boost::numeric::odeint;

// Chief position, velocity (0..5), deputy position, velocity (6..11), deputy mass (12), scaled:
// lengths by a_c, time by 1/n_c (so mu = 1 and a chief revolution is 2 pi), mass by m0; and
// (13) the delta-v applied so far, the integral of nu T / m, in units of a_c n_c.
using flight_state = std::array<double, 14>;
using base_stepper = odeint::runge_kutta_fehlberg78<flight_state>;

std::string num(double x, int precision = 10) {
  std::ostringstream s;
  s.precision(precision);
  s << x;
  return s.str();
}

struct scaled_system {
  double n = 0;  // chief mean motion [rad/s]: t_s = tau / n
  bool with_j2 = false;
  double j2_radius = 0;  // R_E / a_c
  bool thrust_on = false;
  double thrust_scaled = 0;  // T / (m0 a n^2): the thrust acceleration at m = m0, scaled
  double mdot_scaled = 0;    // (T / c) / (m0 n)
  const std::function<vec3(double)>* direction = nullptr;
  const std::function<double(double, const vec3&)>* availability = nullptr;  // null or empty: nu = 1
  double length_m = 1;                                                       // a_c: positions are scaled by it

  vec3 gravity(const vec3& r) const {
    vec3 g = point_mass_acceleration(r, 1.0);
    if (with_j2) g += j2_acceleration(r, 1.0, constants::j2, j2_radius);
    return g;
  }

  void operator()(const flight_state& x, flight_state& dx, double tau) const {
    const Eigen::Map<const vec3> rc(x.data()), vc(x.data() + 3), rd(x.data() + 6), vd(x.data() + 9);
    Eigen::Map<vec3>(dx.data()) = vc;
    Eigen::Map<vec3>(dx.data() + 3) = gravity(rc);
    Eigen::Map<vec3>(dx.data() + 6) = vd;
    vec3 acc = gravity(rd);
    dx[12] = 0.0;
    dx[13] = 0.0;
    if (thrust_on) {
      const double t_s = tau / n;
      const vec3 dir = (*direction)(t_s);
      const double norm = dir.norm();
      if (!(std::abs(norm - 1.0) <= 1e-9))
        throw std::invalid_argument("fly_truth: direction_rtn(" + num(t_s) + " s) has norm " + num(norm) +
                                    "; a unit vector (r, t, n) is required");
      // The deputy's own osculating RTN frame (model.md sec. 1, 9); the basis is scale-free.
      const double nu = availability && *availability ? (*availability)(t_s, vec3(rd * length_m)) : 1.0;
      const double thrust_acceleration = nu * thrust_scaled / x[12];  // nu T / m, the deputy's own
      acc += thrust_acceleration * (rtn_basis({rd, vd}) * dir);
      dx[12] = -nu * mdot_scaled;
      dx[13] = thrust_acceleration;
    }
    Eigen::Map<vec3>(dx.data() + 9) = acc;
  }
};

struct flight_error {
  std::string message;
};

// Keplerian elements, then mean elements for j2 (model.md sec. 11).
keplerian_elements mean_elements(const cartesian_state& s, truth_model model) {
  const keplerian_elements osc = to_elements(s);
  return model == truth_model::j2 ? osculating_to_mean(osc) : osc;
}

void validate(double mass_kg, double duration_s, const thrust_schedule& thrust, const truth_settings& settings) {
  auto bad = [](const std::string& what) { throw std::invalid_argument("fly_truth: " + what); };
  if (!(mass_kg > 0.0) || !std::isfinite(mass_kg)) bad("mass_kg " + num(mass_kg) + " must be positive");
  if (!(duration_s > 0.0) || !std::isfinite(duration_s)) bad("duration_s " + num(duration_s) + " must be positive");
  if (!(settings.rel_tol > 0.0) || !(settings.abs_tol > 0.0)) bad("rel_tol and abs_tol must be positive");
  if (settings.max_steps <= 0) bad("max_steps must be positive");
  if (!(thrust.thrust_N >= 0.0) || !std::isfinite(thrust.thrust_N)) bad("thrust_N must be >= 0");
  const bool any_burn = thrust.on_at_start || !thrust.switch_times_s.empty();
  if (thrust.thrust_N > 0.0 && any_burn) {
    if (!(thrust.exhaust_velocity_mps > 0.0) || !std::isfinite(thrust.exhaust_velocity_mps))
      bad("exhaust_velocity_mps " + num(thrust.exhaust_velocity_mps) + " must be positive when thrusting");
    if (!thrust.direction_rtn) bad("direction_rtn is empty but the schedule thrusts");
  }
  double prev = 0.0;
  for (double t : thrust.switch_times_s) {
    if (!(t > prev) || !(t < duration_s))
      bad("switch_times_s must be strictly increasing inside (0, " + num(duration_s) + ") s; got " + num(t));
    prev = t;
  }
  prev = 0.0;
  for (double t : settings.sample_times_s) {
    if (!(t >= prev) || !(t <= duration_s))
      bad("sample_times_s must be non-decreasing within [0, " + num(duration_s) + "] s; got " + num(t));
    prev = t;
  }
}

// Breakpoints: every switching time, sample time and tf; arcs are integrated between them.
std::vector<double> breakpoints(double duration_s, const thrust_schedule& thrust, const truth_settings& settings) {
  std::vector<double> stops = thrust.switch_times_s;
  stops.insert(stops.end(), settings.sample_times_s.begin(), settings.sample_times_s.end());
  for (double t : thrust.availability_edges_s)
    if (t > 0 && t < duration_s) stops.push_back(t);
  stops.push_back(duration_s);
  std::sort(stops.begin(), stops.end());
  stops.erase(std::unique(stops.begin(), stops.end()), stops.end());
  if (!stops.empty() && stops.front() == 0.0) stops.erase(stops.begin());
  return stops;
}

using controlled_stepper = odeint::result_of::make_controlled<base_stepper>::type;

}  // namespace

cartesian_state deputy_cartesian_state(const keplerian_elements& chief_mean, const vec6& roe_m, truth_model model) {
  const keplerian_elements deputy_mean = deputy_from_roe(chief_mean, roe_m);
  return to_cartesian(model == truth_model::j2 ? mean_to_osculating(deputy_mean) : deputy_mean);
}

namespace {

// One flight of fly_truth: the scaled system and state, and what the arcs between
// breakpoints share (the step size, the counters). The controlled stepper is a local of
// fly(): built in a member initializer, its copy of the stepper's unset buffers draws
// GCC 12's -Wuninitialized.
class truth_flight {
 public:
  truth_flight(const keplerian_elements& chief_mean, const vec6& roe_initial_m, double mass_kg,
               const thrust_schedule& thrust, const truth_settings& settings)
      : m_thrust(thrust), m_settings(settings), m_model(settings.model), m_mass_kg(mass_kg), m_on(thrust.on_at_start) {
    // Initial conditions: mean elements -> osculating (j2) -> ECI (model.md sec. 9, 11).
    const keplerian_elements chief_osc = m_model == truth_model::j2 ? mean_to_osculating(chief_mean) : chief_mean;
    const cartesian_state chief0 = to_cartesian(chief_osc);
    const cartesian_state deputy0 = deputy_cartesian_state(chief_mean, roe_initial_m, m_model);

    const double a = chief_mean.semi_major_axis_m;
    const double n = std::sqrt(constants::mu_earth / (a * a * a));
    m_a = a;
    m_n = n;
    m_v_unit = a * n;
    const double acc_unit = a * n * n;
    m_r_min = constants::earth_radius_m / a;  // the Earth's surface, scaled

    m_sys.n = n;
    m_sys.with_j2 = m_model == truth_model::j2;
    m_sys.j2_radius = constants::earth_radius_m / a;
    m_sys.direction = &thrust.direction_rtn;
    m_sys.availability = &thrust.availability;
    m_sys.length_m = a;
    if (thrust.thrust_N > 0.0) {
      m_sys.thrust_scaled = thrust.thrust_N / (mass_kg * acc_unit);
      m_sys.mdot_scaled = thrust.thrust_N / thrust.exhaust_velocity_mps / (mass_kg * n);
    }

    Eigen::Map<vec3>(m_x.data()) = chief0.position_m / a;
    Eigen::Map<vec3>(m_x.data() + 3) = chief0.velocity_mps / m_v_unit;
    Eigen::Map<vec3>(m_x.data() + 6) = deputy0.position_m / a;
    Eigen::Map<vec3>(m_x.data() + 9) = deputy0.velocity_mps / m_v_unit;
    m_x[12] = 1.0;
  }

  // The flight through the breakpoints `stops` (ending at tf); a failed flight is a
  // result with ok false and the reason. Called once: the result (its samples) is moved out.
  truth_result fly(const std::vector<double>& stops) {
    auto controlled = odeint::make_controlled(m_settings.abs_tol, m_settings.rel_tol, base_stepper());
    try {
      if (const char* who = below_surface(m_x))
        throw flight_error{std::string("the ") + who + " starts below the Earth's surface"};
      record_samples_at(0.0);
      for (double stop_s : stops) {
        fly_arc(stop_s, controlled);
        m_t_s = stop_s;
        record_samples_at(stop_s);
        if (m_next_switch < m_thrust.switch_times_s.size() && m_thrust.switch_times_s[m_next_switch] == stop_s) {
          m_on = !m_on;
          ++m_next_switch;
        }
      }
      // Final mean ROE (model.md sec. 9): conversions that can fail on a wild final orbit.
      const cartesian_state chief_f = unscale(m_x, 0), deputy_f = unscale(m_x, 6);
      m_result.final_roe_m = roe_from_elements(mean_elements(chief_f, m_model), mean_elements(deputy_f, m_model));
    } catch (const flight_error& e) {
      m_result.ok = false;
      m_result.message = e.message;
      return std::move(m_result);
    } catch (const std::domain_error& e) {
      // The flown orbit left the domain of the element conversions (e.g. escaped, or reached
      // the critical inclination): a status of this flight, not a bad input.
      m_result.ok = false;
      m_result.message = std::string("at t = ") + num(m_t_s) + " s: " + e.what();
      return std::move(m_result);
    } catch (const std::runtime_error& e) {
      m_result.ok = false;
      m_result.message = std::string("at t = ") + num(m_t_s) + " s: " + e.what();
      return std::move(m_result);
    }
    m_result.final_mass_kg = m_x[12] * m_mass_kg;
    m_result.delta_v_mps = m_x[13] * m_v_unit;
    m_result.ok = true;
    return std::move(m_result);
  }

 private:
  cartesian_state unscale(const flight_state& y, int offset) const {
    return cartesian_state{Eigen::Map<const vec3>(y.data() + offset) * m_a,
                           Eigen::Map<const vec3>(y.data() + offset + 3) * m_v_unit};
  }
  truth_sample make_sample(const flight_state& y, double t_s) const {
    truth_sample s;
    s.t_s = t_s;
    s.chief = unscale(y, 0);
    s.deputy = unscale(y, 6);
    s.relative_rtn_m = rtn_basis(s.chief).transpose() * (s.deputy.position_m - s.chief.position_m);
    s.mean_roe_m = roe_from_elements(mean_elements(s.chief, m_model), mean_elements(s.deputy, m_model));
    s.mass_kg = y[12] * m_mass_kg;
    return s;
  }
  // The samples requested at t_s (the current state is there).
  void record_samples_at(double t_s) {
    const auto& samples = m_settings.sample_times_s;
    while (m_next_sample < samples.size() && samples[m_next_sample] == t_s) {
      m_result.samples.push_back(make_sample(m_x, t_s));
      ++m_next_sample;
    }
  }
  // Which spacecraft, if any, is below the Earth's surface.
  const char* below_surface(const flight_state& y) const {
    if (Eigen::Map<const vec3>(y.data()).norm() < m_r_min) return "chief";
    if (Eigen::Map<const vec3>(y.data() + 6).norm() < m_r_min) return "deputy";
    return nullptr;
  }

  // The arc from the current time to the breakpoint stop_s, with the thrust as it is now,
  // by the flight's controlled stepper.
  void fly_arc(double stop_s, controlled_stepper& controlled) {
    m_sys.thrust_on = m_on && m_thrust.thrust_N > 0.0;
    const double tau_end = m_n * stop_s;
    while (m_tau < tau_end) {
      if (m_result.steps >= m_settings.max_steps)
        throw flight_error{"step budget of " + std::to_string(m_settings.max_steps) +
                           " steps exhausted at t = " + num(m_tau / m_n) + " s"};
      const double remaining = tau_end - m_tau;
      const bool clipped = m_dt_free >= remaining;
      double dt = clipped ? remaining : m_dt_free;
      double t_try = m_tau;
      const flight_state x_prev = m_x;
      if (controlled.try_step(m_sys, m_x, t_try, dt) != odeint::success) {
        m_dt_free = dt;  // reduced by the controller
        if (!(m_dt_free > 1e-12)) throw flight_error{"step size underflow at t = " + num(m_tau / m_n) + " s"};
        if (++m_rejected > m_settings.max_steps)
          throw flight_error{"step budget exhausted: " + std::to_string(m_rejected) +
                             " rejected steps by t = " + num(m_tau / m_n) + " s"};
        continue;
      }
      const double tau_prev = m_tau;
      m_tau = clipped ? tau_end : t_try;  // land exactly on the breakpoint
      m_dt_free = clipped ? std::max(m_dt_free, dt) : dt;
      ++m_result.steps;
      if (!std::all_of(m_x.begin(), m_x.end(), [](double v) { return std::isfinite(v); }))
        throw flight_error{"the integrator produced a non-finite state at t = " + num(m_tau / m_n) + " s"};
      if (!(m_x[12] > 0.0)) throw flight_error{"the deputy's mass reached zero by t = " + num(m_tau / m_n) + " s"};
      if (const char* who = below_surface(m_x))
        throw flight_error{std::string("the ") + who + " reaches the Earth's surface at t = " +
                           num(surface_crossing_tau(x_prev, tau_prev) / m_n, 8) + " s"};
    }
  }

  // Where the step from (tau_prev, x_prev) to the current time crosses the Earth's surface:
  // located within the step by bisection on the step length (plain RKF78 steps from the
  // step's start, accurate to the controlled step's own error).
  double surface_crossing_tau(const flight_state& x_prev, double tau_prev) {
    double lo = 0.0, hi = m_tau - tau_prev;
    for (int k = 0; k < 60; ++k) {
      const double mid = 0.5 * (lo + hi);
      flight_state y;
      m_plain.do_step(m_sys, x_prev, tau_prev, y, mid);
      (below_surface(y) ? hi : lo) = mid;
    }
    return tau_prev + hi;
  }

  const thrust_schedule& m_thrust;
  const truth_settings& m_settings;
  truth_model m_model;
  double m_mass_kg;
  double m_a = 0, m_n = 0, m_v_unit = 0;  // the scales: length a_c, time 1/n_c, velocity a_c n_c
  double m_r_min = 0;
  scaled_system m_sys;
  flight_state m_x{};
  base_stepper m_plain;
  double m_tau = 0.0, m_t_s = 0.0;
  double m_dt_free = 1e-2;  // first trial step [1/n]; the controller adapts it at once
  std::size_t m_next_switch = 0, m_next_sample = 0;
  int m_rejected = 0;
  bool m_on;
  truth_result m_result;
};

}  // namespace

truth_result fly_truth(const keplerian_elements& chief_mean, const vec6& roe_initial_m, double mass_kg,
                       double duration_s, const thrust_schedule& thrust, const truth_settings& settings) {
  validate(mass_kg, duration_s, thrust, settings);
  truth_flight flight(chief_mean, roe_initial_m, mass_kg, thrust, settings);
  return flight.fly(breakpoints(duration_s, thrust, settings));
}

}  // namespace roeopt
