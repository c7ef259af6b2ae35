#include "solve/fixed_steering.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <sstream>

#include "dynamics/thrust_availability.hpp"

#include "core/constants.hpp"
#include "core/gauss_legendre.hpp"
#include "solve/burn_constraints.hpp"
#include "solve/damped_newton.hpp"
#include "solve/plan_export.hpp"
#include "solve/solve_steps.hpp"
#include "solve/solver.hpp"

namespace roeopt {

vec3 fixed_direction(double alpha_rad, double beta_rad) {
  return {std::sin(alpha_rad) * std::cos(beta_rad), std::cos(alpha_rad) * std::cos(beta_rad), std::sin(beta_rad)};
}

const fixed_burn* fixed_plan::burn_at(double t_s) const {
  if (burns.empty()) return nullptr;
  std::size_t j = 0;
  while (j + 1 < burns.size() && burns[j + 1].start_s <= t_s) ++j;
  return &burns[j];
}

bool fixed_plan::thrust_on_at(double t_s) const {
  const fixed_burn* b = burn_at(t_s);
  return b && t_s >= b->start_s && t_s < b->start_s + burn_s;
}

namespace {

vec3 direction_alpha_rate(double alpha, double beta) {
  return {std::cos(alpha) * std::cos(beta), -std::sin(alpha) * std::cos(beta), 0.0};
}
vec3 direction_beta_rate(double alpha, double beta) {
  return {-std::sin(alpha) * std::sin(beta), -std::cos(alpha) * std::sin(beta), std::cos(beta)};
}

int unknowns_per_burn(const transfer_problem& problem) { return problem.planar() ? 2 : 3; }

// The mass at burn j's start: m0 less T/c per second of the j burns before it.
double mass_before(const transfer_problem& problem, const fixed_plan& plan, std::size_t j) {
  return problem.mass_kg - problem.thrust_N / problem.exhaust_velocity_mps * static_cast<double>(j) * plan.burn_s;
}

// The 8-point Gauss rule on panels of at most 1/16 of the period (pi/8 rad of theta, the
// semi-analytic shooting map's longest panel) and of the model's own limit
// (planner_model::quadrature_panel_limit: an eccentric chief's B varies fast near
// perigee) over [0, length] of a burn: f(tau, weight) for each node, tau from the burn's
// start. M and T/m are smooth on a burn, M a trigonometric polynomial of low degree in
// theta: the rule's error on a panel of n h is (n h)^17 (8!)^4 / (17 (16!)^3) times the
// 16th derivative, 2e-30 of a first harmonic's size at n h = pi/8 and 1e-25 of a second's,
// at rounding level. (Panels of 1/64 of the period gave the same plans to 4e-16 in the
// switch times, in 2.2 times the time: case B 25.4 under min_burn_s 900.)
double fixed_panel_s(const planner_model& model) { return model.longest_gauss_panel_rad() / model.mean_motion(); }
template <class F>
void burn_quadrature(double length_s, double panel_s, F&& f) {
  if (!(length_s > 0)) return;
  const int panels = std::max(1, static_cast<int>(std::ceil(length_s / panel_s)));
  const double h = length_s / panels;
  for (int p = 0; p < panels; ++p) {
    const double mid = (p + 0.5) * h;
    for (std::size_t q = 0; q < gauss_nodes.size(); ++q) f(mid + 0.5 * h * gauss_nodes[q], 0.5 * h * gauss_weights[q]);
  }
}

// The 1e-6 s of the operations' limits: an iterate is held to the limits within it, and
// the answer's burns and coasts meet them to it. Far below any thruster's timing (ms) and
// far above the rounding of a switch time (2e-12 s at t ~ 1e4 s); the tests check the
// burn lengths to it.
constexpr double limit_slack_s = 1e-6;

// Every burn (each `length_s` long) inside [0, tf], in order, each coast between two at
// least min_coast_s: an iterate outside is refused, so that damped Newton bisects its
// step, and the answer meets them.
bool burns_fit(const fixed_plan& p, double length_s, double tf, double min_coast_s) {
  for (std::size_t j = 0; j < p.burns.size(); ++j) {
    const double s = p.burns[j].start_s;
    if (!(s >= -limit_slack_s && s + length_s <= tf + limit_slack_s)) return false;
    if (j > 0 && !(s - (p.burns[j - 1].start_s + length_s) >= min_coast_s - limit_slack_s)) return false;
  }
  return true;
}

// Why `burns` burns of at least `length_s` cannot be solved for (the thrust restricted, or
// they and their coasts longer than the transfer), or empty. `length_name` names the length
// in the message.
std::string fixed_plan_refusal(const transfer_problem& problem, int burns, double length_s, double min_coast_s,
                               const char* length_name) {
  if (problem.thrust_restricted())
    return std::string("the thrust is not always fully available: k burns do not cost k ") + length_name +
           " of full thrust";
  if (!(burns * length_s + (burns - 1) * min_coast_s <= problem.duration_s))
    return "the burns and coasts do not fit in the transfer";
  return {};
}

// X(tf) - Xf of a plan on the problem's dimensions and, with_jacobian, its Jacobian
// over the unknowns (with_length: and d X(tf) / d (n burn_s) as a last column), from
// one evaluation: the residual of every Newton system here.
newton_evaluation target_residual(const transfer_problem& problem, const planner_model& model, const fixed_plan& p,
                                  bool with_jacobian, bool with_length) {
  newton_evaluation r;
  const fixed_evaluation e = evaluate_fixed_plan(problem, model, p, with_jacobian);
  r.ok = true;
  r.residual = (e.roe_final_m - problem.roe_final_m).head(problem.dimension);
  if (with_jacobian && with_length) {
    r.jacobian.resize(e.jacobian.rows(), e.jacobian.cols() + 1);
    r.jacobian << e.jacobian, e.length_rate;
  } else if (with_jacobian) {
    r.jacobian = e.jacobian;
  }
  return r;
}

// A converged plan's burns put in their ranges: alpha in (-pi, pi], beta in [-pi/2,
// pi/2] (beyond, the same direction is beta' = +-pi - beta with alpha turned by pi), the
// start inside [0, tf - burn_s] (burns_fit allowed limit_slack_s).
void normalise_burns(fixed_plan& p, double tf) {
  for (fixed_burn& b : p.burns) {
    b.beta_rad = std::remainder(b.beta_rad, 2 * constants::pi);
    if (std::abs(b.beta_rad) > constants::pi / 2) {
      b.beta_rad = std::copysign(constants::pi, b.beta_rad) - b.beta_rad;
      b.alpha_rad += constants::pi;
    }
    b.alpha_rad = std::remainder(b.alpha_rad, 2 * constants::pi);
    b.start_s = std::clamp(b.start_s, 0.0, tf - p.burn_s);
  }
}

}  // namespace

fixed_evaluation evaluate_fixed_plan(const transfer_problem& problem, const planner_model& model,
                                     const fixed_plan& plan, bool with_jacobian) {
  fixed_evaluation out;
  const double tf = problem.duration_s, n = model.mean_motion();
  const double panel_s = fixed_panel_s(model);
  const double flow = problem.thrust_N / problem.exhaust_velocity_mps;
  const int per = unknowns_per_burn(problem), dim = problem.dimension;
  out.roe_final_m = model.transition(tf, 0.0) * problem.roe_initial_m;
  if (with_jacobian) {
    out.jacobian = matx::Zero(dim, per * static_cast<int>(plan.burns.size()));
    out.length_rate = vecx::Zero(dim);
  }
  for (std::size_t j = 0; j < plan.burns.size(); ++j) {
    const fixed_burn& b = plan.burns[j];
    const double m_start = mass_before(problem, plan, j);
    mat63 g = mat63::Zero(), g_rate = mat63::Zero(), g_length = mat63::Zero();
    burn_quadrature(plan.burn_s, panel_s, [&](double tau, double w) {
      const double mass = m_start - flow * tau;
      const double accel = problem.thrust_N / mass;
      if (with_jacobian) {
        mat63 m, m_rate;
        model.final_influence_and_rate(b.start_s + tau, tf, m, m_rate);
        g += w * accel * m;
        g_rate += w * accel * m_rate;
        // Lengthening every burn by d lowers burn j's masses by T/c j d: d(T/m)/d burn_s
        // = T (T/c) j / m^2.
        g_length += w * problem.thrust_N * flow * static_cast<double>(j) / (mass * mass) * m;
      } else {
        g += w * accel * model.final_influence(b.start_s + tau, tf);
      }
    });
    const vec3 u = fixed_direction(b.alpha_rad, b.beta_rad);
    out.roe_final_m += g * u;
    if (!with_jacobian) continue;
    const int col = per * static_cast<int>(j);
    // The start as n t: d/d(n s) = (1/n) d/ds.
    out.jacobian.col(col) = (g_rate * u).head(dim) / n;
    out.jacobian.col(col + 1) = (g * direction_alpha_rate(b.alpha_rad, b.beta_rad)).head(dim);
    if (per == 3) out.jacobian.col(col + 2) = (g * direction_beta_rate(b.alpha_rad, b.beta_rad)).head(dim);
    // d G_j / d burn_s: the integrand at the burn's end (Leibniz) and the masses' change.
    const double end_accel = problem.thrust_N / (m_start - flow * plan.burn_s);
    out.length_rate += ((end_accel * model.final_influence(b.start_s + plan.burn_s, tf) + g_length) * u).head(dim) / n;
  }
  out.mass_final_kg = mass_before(problem, plan, plan.burns.size());
  return out;
}

namespace {

// One burn of a Runge-Kutta flight: constant thrust T along u over [start_s, end_s].
struct flown_burn {
  double start_s, end_s;
  vec3 u;
};

// X(tf) and m(tf) by classical Runge-Kutta of burns in start order (integrate_fixed_plan's
// flight), and, where asked, the mass at each burn's end.
fixed_evaluation fly_burns(const transfer_problem& problem, const planner_model& model,
                           const std::vector<flown_burn>& burns, std::vector<double>* mass_after_kg = nullptr) {
  const double tf = problem.duration_s;
  const double period_s = constants::two_pi / model.mean_motion();
  const double flow = problem.thrust_N / problem.exhaust_velocity_mps;
  vec6 x = problem.roe_initial_m;
  double m = problem.mass_kg;
  double burn_steps = 0;
  // dX/dt = A(t) X + B(t) T/m u on a burn, A(t) X on a coast; dm/dt = -T/c on a burn.
  const auto flow_of = [&](double t, const vec6& state, double mass, const vec3* u, vec6& dx, double& dm) {
    dx = model.state_matrix_at(t) * state;
    dm = 0;
    if (u) {
      dx += model.control_matrix(t) * (problem.thrust_N / mass * *u);
      dm = -flow;
    }
  };
  const auto segment = [&](double t0, double t1, const vec3* u) {
    if (!(t1 > t0)) return;
    // Steps of at most P/1024 on a coast (RK4's error ~ (n h)^5 / 120 a step, ~1e-10 m
    // over the transfer at 2 km) and P/4096 on a burn (its thrust's turn-on edges are the
    // segment's ends, so the integrand is smooth inside: 1.5 s, (n h)^5 / 120 ~ 7e-17 a
    // step; 1/8 s before, 12 times the steps for the same flight to 1e-10 m).
    const double most = u ? period_s / 4096 : period_s / 1024;
    const int steps = std::max(1, static_cast<int>(std::ceil((t1 - t0) / most)));
    if (u) burn_steps += steps;
    const double h = (t1 - t0) / steps;
    for (int s = 0; s < steps; ++s) {
      const double t = t0 + s * h;
      vec6 k1, k2, k3, k4;
      double l1, l2, l3, l4;
      flow_of(t, x, m, u, k1, l1);
      flow_of(t + h / 2, x + h / 2 * k1, m + h / 2 * l1, u, k2, l2);
      flow_of(t + h / 2, x + h / 2 * k2, m + h / 2 * l2, u, k3, l3);
      flow_of(t + h, x + h * k3, m + h * l3, u, k4, l4);
      x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      m += h / 6 * (l1 + 2 * l2 + 2 * l3 + l4);
    }
  };
  double t = 0;
  for (const flown_burn& b : burns) {
    segment(t, b.start_s, nullptr);
    segment(b.start_s, b.end_s, &b.u);
    if (mass_after_kg) mass_after_kg->push_back(m);
    t = b.end_s;
  }
  segment(t, tf, nullptr);
  fixed_evaluation out;
  out.roe_final_m = x;
  out.mass_final_kg = m;
  out.mass_rounding_kg = (burn_steps + 16) * std::numeric_limits<double>::epsilon() * problem.mass_kg;
  return out;
}

}  // namespace

fixed_evaluation integrate_fixed_plan(const transfer_problem& problem, const planner_model& model,
                                      const fixed_plan& plan) {
  std::vector<flown_burn> burns;
  for (const fixed_burn& b : plan.burns)
    burns.push_back({b.start_s, b.start_s + plan.burn_s, fixed_direction(b.alpha_rad, b.beta_rad)});
  return fly_burns(problem, model, burns);
}

burn_table_check check_burn_table(const transfer_problem& problem, const solver_options& options,
                                  const fixed_plan& plan, const solve_result& result) {
  burn_table_check out;
  const auto burns = burn_intervals_s(result, problem.duration_s);
  std::vector<burn_record> records;
  try {
    records = burn_records(problem, options, result, burns);
  } catch (const std::exception& e) {
    out.line = std::string("the burn table's propagation failed: ") + e.what() + ", FAILS";
    return out;
  }
  if (records.size() != plan.burns.size()) {
    out.line = "the burn table has " + std::to_string(records.size()) + " burns, the plan " +
               std::to_string(plan.burns.size()) + ", FAILS";
    return out;
  }
  const double flow = problem.thrust_N / problem.exhaust_velocity_mps;
  std::vector<flown_burn> table;
  out.worst_angle_rad = 0;
  out.worst_direction = 0;
  for (std::size_t j = 0; j < records.size(); ++j) {
    const burn_record& r = records[j];
    const vec3 u = fixed_direction(plan.burns[j].alpha_rad, plan.burns[j].beta_rad);
    const vec3& v = r.dv_rtn_mps;
    out.worst_angle_rad = std::max(out.worst_angle_rad, std::atan2(v.cross(u).norm(), v.dot(u)));
    out.worst_direction = std::max(out.worst_direction, std::abs(v.norm() - r.dv_mps) / r.dv_mps);
    table.push_back({r.start_s, r.end_s, v.norm() > 0 ? vec3(v / v.norm()) : vec3::Zero()});
  }
  // The table flown: each record's own interval at full thrust T along its own vector,
  // by the Runge-Kutta flight (neither the plan's angles, nor its length, nor the
  // quadrature that made the table).
  std::vector<double> flown_mass;
  const fixed_evaluation flown = fly_burns(problem, *problem.planner(), table, &flown_mass);
  out.table_terminal_error_m =
      (flown.roe_final_m - problem.roe_final_m).head(problem.dimension).lpNorm<Eigen::Infinity>();
  out.worst_mass_kg = 0;
  for (std::size_t j = 0; j < records.size(); ++j)
    out.worst_mass_kg = std::max(out.worst_mass_kg, std::abs(records[j].mass_after_kg - flown_mass[j]));
  // Tolerances. The angle to 1e-12 rad: the table's vector is the fixed direction times a
  // positive Gauss sum, parallel to it but for rounding. |vector| / dv off 1 by at most
  // 1e-12 plus 16 ulps of m0 over the burn's drop: dv_mps is c ln of two masses near m0
  // (2 s at 0.035 N and c = 7479 m/s drop 9.4e-6 kg of 350 kg, whose ulp is 6e-9 of it).
  // The masses to the flight's rounding (fixed_evaluation::mass_rounding_kg; at least 1e-12
  // m0): RK4 is exact for the linear mass, and each 1/8-s step adds a rounded term (two
  // burns of 1640 s, case B 25.4 under min_burn_s 1100: 6.5e-10 kg, 1.9e-12 of m0, within
  // its 26,256 steps' 2.0e-9 kg). The target to accept_terminal_error_m, as any plan's.
  const double drop = flow * plan.burn_s;
  const double direction_tolerance = 1e-12 + 16 * std::numeric_limits<double>::epsilon() * problem.mass_kg / drop;
  out.ok = out.worst_angle_rad <= 1e-12 && out.worst_direction <= direction_tolerance &&
           out.worst_mass_kg <= std::max(1e-12 * problem.mass_kg, flown.mass_rounding_kg) &&
           out.table_terminal_error_m <= options.accept_terminal_error_m;
  std::ostringstream line;
  line.precision(3);
  line << "the burn table flown (each burn's RTN vector at full thrust over its interval, Runge-Kutta): target "
       << out.table_terminal_error_m << " m, masses after each burn off by at most " << out.worst_mass_kg
       << " kg; its vectors along the plan's directions to " << out.worst_angle_rad
       << " rad, |dv vector| / dv off 1 by at most " << out.worst_direction << ", " << (out.ok ? "ok" : "FAILS");
  out.line = line.str();
  return out;
}

std::vector<propagated_sample> sample_fixed_plan(const transfer_problem& problem, const fixed_plan& plan,
                                                 const std::vector<double>& times_s) {
  const auto model = problem.planner();
  const double flow = problem.thrust_N / problem.exhaust_velocity_mps;
  std::vector<propagated_sample> out;
  out.reserve(times_s.size());
  for (double t : times_s) {
    propagated_sample s;
    s.t_s = t;
    s.roe_m = model->transition(t, 0.0) * problem.roe_initial_m;
    s.mass_kg = problem.mass_kg;
    s.lambda_m = NAN;  // no costates: the steering is not the primer's
    s.primer = vec3::Constant(NAN);
    if (plan.thrust_on_at(t)) {
      const fixed_burn& on = *plan.burn_at(t);
      s.thrust_on = true;
      s.thrust_direction = fixed_direction(on.alpha_rad, on.beta_rad);
    }
    for (std::size_t j = 0; j < plan.burns.size(); ++j) {
      const fixed_burn& b = plan.burns[j];
      const vec3 u = fixed_direction(b.alpha_rad, b.beta_rad);
      const double flown = std::clamp(t - b.start_s, 0.0, plan.burn_s);
      if (!(flown > 0)) continue;
      const double m_start = mass_before(problem, plan, j);
      vec6 dx = vec6::Zero();
      burn_quadrature(flown, fixed_panel_s(*model), [&](double tau, double w) {
        const double tt = b.start_s + tau;
        dx += w * problem.thrust_N / (m_start - flow * tau) *
              (model->transition(t, tt) * (model->control_matrix(tt) * u));
      });
      s.roe_m += dx;
      s.mass_kg = m_start - flow * flown;
    }
    out.push_back(s);
  }
  return out;
}

std::vector<fixed_plan> fixed_plan_starts(const transfer_problem& problem, int burns, double burn_s) {
  std::vector<fixed_plan> out;
  const double tf = problem.duration_s;
  const double span = tf - burn_s;  // the latest start
  if (burns < 1 || !(span > 0)) return out;
  const double pi = constants::pi;
  // Directions: the first burn along-track, radial, or between, and burn j turned from it
  // by 2 pi j / k, so that the k delta-v vectors sum to zero (a target near the free
  // drift needs nearly none: with the signs merely alternating, three burns start with a
  // whole burn's delta-v to undo, and measured, no start of three converged); 3-D starts
  // in the plane first (a target whose out-of-plane change is zero has the planar
  // solutions), then tilted out of it by 45 deg, alternately up and down.
  const std::vector<double> alphas = {0.0, pi / 2, pi / 4, 3 * pi / 4};
  const std::vector<double> tilts = problem.planar() ? std::vector<double>{0.0} : std::vector<double>{0.0, pi / 4};
  for (const double tilt : tilts)
    for (const double offset : {0.5, 0.25, 0.75})
      for (const double alpha : alphas) {
        fixed_plan p;
        p.burn_s = burn_s;
        for (int j = 0; j < burns; ++j) {
          fixed_burn b;
          b.start_s = span * (j + offset) / burns;
          b.alpha_rad = alpha + 2 * pi * j / burns;
          b.beta_rad = j % 2 ? tilt : -tilt;
          p.burns.push_back(b);
        }
        out.push_back(p);
      }
  return out;
}

std::vector<fixed_plan> fixed_plan_starts_from(const transfer_problem& problem, const vec6& lambda0,
                                               const std::vector<std::array<double, 2>>& burns_s, int burns,
                                               double burn_s) {
  std::vector<fixed_plan> out;
  // At most the first 16 burns (the mask walk below takes 2^count steps; the spread
  // starts of fixed_plan_starts cover plans that need later ones).
  const int count = std::min(static_cast<int>(burns_s.size()), 16);
  if (burns < 1 || burns > count || !lambda0.allFinite()) return out;
  const auto model = problem.planner();
  const double span = problem.duration_s - burn_s;
  // Every choice of `burns` of the `count` burns, in lexicographic order (a bit mask
  // walk: count is a handful), at most 20 of them: every choice of 3 of 6 burns, or of 2
  // of 6 (15; the tests' near-drift optimum has four burns, 6 pairs); each costs a Newton
  // solve, and the spread starts follow where none converges.
  constexpr std::size_t most = 20;
  for (unsigned mask = 0; mask < (1u << count) && out.size() < most; ++mask) {
    if (std::popcount(mask) != burns) continue;
    fixed_plan p;
    p.burn_s = burn_s;
    for (int j = 0; j < count; ++j) {
      if (!((mask >> j) & 1u)) continue;
      const double centre = 0.5 * (burns_s[static_cast<std::size_t>(j)][0] + burns_s[static_cast<std::size_t>(j)][1]);
      const vec3 primer = model->primer_map(centre) * lambda0;
      fixed_burn b;
      b.start_s = std::clamp(centre - 0.5 * burn_s, 0.0, span);
      b.alpha_rad = std::atan2(primer(0), primer(1));
      b.beta_rad = problem.planar() || !(primer.norm() > 0) ? 0.0 : std::asin(primer(2) / primer.norm());
      p.burns.push_back(b);
    }
    out.push_back(p);
  }
  return out;
}

fixed_steering_outcome solve_fixed_steering(const transfer_problem& problem, const solver_options& options, int burns,
                                            double burn_s, double min_coast_s,
                                            const std::vector<fixed_plan>& extra_starts) {
  fixed_steering_outcome out;
  out.message = fixed_plan_refusal(problem, burns, burn_s, min_coast_s, "min_burn_s");
  if (!out.message.empty()) return out;
  const double tf = problem.duration_s;
  const auto model = problem.planner();
  const double n = model->mean_motion();
  const int per = unknowns_per_burn(problem), dim = problem.dimension;
  const int size = per * burns;
  const auto plan_of = [&](const vecx& z) {
    fixed_plan p;
    p.burn_s = burn_s;
    for (int j = 0; j < burns; ++j)
      p.burns.push_back({z(per * j) / n, z(per * j + 1), per == 3 ? z(per * j + 2) : 0.0});
    return p;
  };
  const auto fits = [&](const fixed_plan& p) { return burns_fit(p, burn_s, tf, min_coast_s); };
  const auto function = [&](const vecx& z, bool with_jacobian) {
    const fixed_plan p = plan_of(z);
    if (!fits(p)) {
      newton_evaluation r;
      r.error = "a burn outside [0, tf] or a coast shorter than min_coast_s";
      return r;
    }
    return target_residual(problem, *model, p, with_jacobian, false);
  };
  const vecx tolerances = vecx::Constant(dim, options.position_tolerance_m);
  newton_settings settings = solve_steps::newton_from(options);
  settings.least_squares_if_singular = true;  // the translation family (fixed_steering.hpp)
  // At least 8 halvings (a step that slides along the family is cut to 1/256 of it
  // before a start is given up) and the solver's default 40 iterations (least-norm steps
  // near a singular Jacobian converge linearly, not quadratically).
  settings.max_bisections = std::max(settings.max_bisections, 8);
  settings.max_iterations = std::max(settings.max_iterations, 40);
  std::vector<fixed_plan> starts = extra_starts;
  const std::vector<fixed_plan> spread = fixed_plan_starts(problem, burns, burn_s);
  starts.insert(starts.end(), spread.begin(), spread.end());
  std::string last;
  for (const fixed_plan& start : starts) {
    if (static_cast<int>(start.burns.size()) != burns || !fits(start)) continue;
    vecx z(size);
    for (int j = 0; j < burns; ++j) {
      const fixed_burn& b = start.burns[static_cast<std::size_t>(j)];
      z(per * j) = n * b.start_s;
      z(per * j + 1) = b.alpha_rad;
      if (per == 3) z(per * j + 2) = b.beta_rad;
    }
    ++out.starts_tried;
    const newton_outcome newton = damped_newton(function, z, tolerances, settings);
    out.iterations += newton.iterations;
    if (newton.status != newton_status::converged) {
      last = newton.message;
      continue;
    }
    out.plan = plan_of(newton.unknowns);
    normalise_burns(out.plan, tf);
    const fixed_evaluation e = evaluate_fixed_plan(problem, *model, out.plan, false);
    out.roe_final_m = e.roe_final_m;
    out.mass_final_kg = e.mass_final_kg;
    out.converged = true;
    out.message = "from start " + std::to_string(out.starts_tried) + " of those tried";
    return out;
  }
  std::ostringstream m;
  m << "no start of " << burns << " fixed-steered burns of " << burn_s << " s converged (" << out.starts_tried
    << " tried" << (last.empty() ? "" : "; last: " + last) << ")";
  out.message = m.str();
  return out;
}

namespace {

// x = (n s_j, alpha_j[, beta_j], n ell) of a plan, and back.
vecx length_unknowns_of(const fixed_plan& p, int per, double n) {
  const int burns = static_cast<int>(p.burns.size());
  vecx x(per * burns + 1);
  for (int j = 0; j < burns; ++j) {
    const fixed_burn& b = p.burns[static_cast<std::size_t>(j)];
    x(per * j) = n * b.start_s;
    x(per * j + 1) = b.alpha_rad;
    if (per == 3) x(per * j + 2) = b.beta_rad;
  }
  x(per * burns) = n * p.burn_s;
  return x;
}
fixed_plan length_plan_of(const vecx& x, int per, double n) {
  const int burns = static_cast<int>((x.size() - 1) / per);
  fixed_plan p;
  p.burn_s = x(per * burns) / n;
  for (int j = 0; j < burns; ++j) p.burns.push_back({x(per * j) / n, x(per * j + 1), per == 3 ? x(per * j + 2) : 0.0});
  return p;
}
// [J, d X / d (n ell)] at x.
matx full_jacobian(const transfer_problem& problem, const planner_model& model, const vecx& x, int per,
                   vecx* residual) {
  newton_evaluation r = target_residual(problem, model, length_plan_of(x, per, model.mean_motion()), true, true);
  if (residual) *residual = std::move(r.residual);
  return std::move(r.jacobian);
}

newton_settings family_settings(const solver_options& options) {
  newton_settings settings = solve_steps::newton_from(options);
  settings.least_squares_if_singular = true;  // the translation family and mu's left null vector
  // As solve_fixed_steering's: at least 8 halvings and 40 iterations.
  settings.max_bisections = std::max(settings.max_bisections, 8);
  settings.max_iterations = std::max(settings.max_iterations, 40);
  return settings;
}

}  // namespace

// (fixed_steering.hpp.) The rank threshold 1e-6 of the largest singular value: near the
// drift the rows' near-coincidence leaves one of ~1e-8 of it, the masses' difference
// between burns.
matx family_directions(const matx& j, int per, int burns) {
  const int size = static_cast<int>(j.cols());
  Eigen::JacobiSVD<matx> svd(j, Eigen::ComputeFullV);
  const vecx& sigma = svd.singularValues();
  int rank = 0;
  for (int i = 0; i < sigma.size(); ++i)
    if (sigma(i) > 1e-6 * sigma(0)) ++rank;
  vecx translation = vecx::Zero(size);
  for (int b = 0; b < burns; ++b) translation(per * b) = 1;
  translation.normalize();
  matx directions = svd.matrixV().rightCols(size - rank);
  // Removed only where it is itself a solution direction (J moves the target along it no
  // more than along the null space, 1e-6 of the largest singular value: the Keplerian
  // symmetry of fixed_steering.hpp, 7e-12 measured near the free drift). Where the
  // transfer changes da (case B: 50 m to 0) it is not (7e-3 to 1.3e-2 measured on case B
  // 25.4): subtracted there, it left directions that leave the family at first order, and
  // each step's re-projection took back 86 % of what the step gained in ell.
  if ((j * translation).norm() <= 1e-6 * sigma(0)) directions -= translation * (translation.transpose() * directions);
  // The translation's own direction (a column that vanishes) dropped: a column below 1e-6
  // of the largest, as for the rank (the projection leaves it at rounding level, ~1e-16).
  Eigen::ColPivHouseholderQR<matx> qr(directions);
  qr.setThreshold(1e-6);
  return matx(qr.householderQ()).leftCols(qr.rank());
}

std::vector<length_probe> probe_length_family(const transfer_problem& problem, const solver_options& options,
                                              const fixed_plan& plan, double step_rad) {
  std::vector<length_probe> out;
  const auto model = problem.planner();
  const double n = model->mean_motion();
  const int per = unknowns_per_burn(problem), dim = problem.dimension;
  const vecx x0 = length_unknowns_of(plan, per, n);
  const int size = static_cast<int>(x0.size());
  const matx q =
      family_directions(full_jacobian(problem, *model, x0, per, nullptr), per, static_cast<int>(plan.burns.size()));
  const vecx tolerances = vecx::Constant(dim, options.position_tolerance_m);
  const newton_settings settings = family_settings(options);
  const auto function = [&](const vecx& x, bool with_jacobian) {
    if (!(x(size - 1) > 0)) {
      newton_evaluation r;
      r.error = "a burn of no length";
      return r;
    }
    return target_residual(problem, *model, length_plan_of(x, per, n), with_jacobian, true);
  };
  for (int d = 0; d < q.cols(); ++d) {
    double side[2] = {NAN, NAN};
    for (int s = 0; s < 2; ++s) {
      const newton_outcome back =
          damped_newton(function, x0 + (s ? -step_rad : step_rad) * q.col(d), tolerances, settings);
      if (back.status == newton_status::converged) side[s] = back.unknowns(size - 1) / n;
    }
    length_probe p;
    p.rise_s = 0.5 * (side[0] + side[1]) - plan.burn_s;
    p.asymmetry_s = 0.5 * std::abs(side[0] - side[1]);
    out.push_back(p);
  }
  return out;
}

fixed_length_outcome solve_fixed_free_length(const transfer_problem& problem, const solver_options& options, int burns,
                                             double min_burn_s, double min_coast_s,
                                             const std::vector<fixed_plan>& extra_starts) {
  fixed_length_outcome out;
  out.message = fixed_plan_refusal(problem, burns, min_burn_s, min_coast_s, "ell");
  if (!out.message.empty()) return out;
  const double tf = problem.duration_s;
  const auto model = problem.planner();
  const double n = model->mean_motion();
  const int per = unknowns_per_burn(problem), dim = problem.dimension;
  const int size = per * burns + 1;
  // As solve_fixed_steering's, with the plan's own length, at least min_burn_s on the
  // family (the KKT iterates may pass below it: their answer is then refused).
  const auto fits = [&](const fixed_plan& p, bool at_least_min) {
    if (!(p.burn_s > 0) || (at_least_min && !(p.burn_s >= min_burn_s - limit_slack_s))) return false;
    return burns_fit(p, p.burn_s, tf, min_coast_s);
  };
  // X(tf) - Xf over x: reaching the family (at_least_min: from a start of min_burn_s or
  // more) and descending along it (below min_burn_s allowed, to see the family pass it).
  const auto family_function = [&](bool at_least_min) {
    return [&, at_least_min](const vecx& x, bool with_jacobian) {
      const fixed_plan p = length_plan_of(x, per, n);
      if (!fits(p, at_least_min)) {
        newton_evaluation r;
        r.error =
            "a burn outside [0, tf], of no length or shorter than min_burn_s, or a coast shorter than min_coast_s";
        return r;
      }
      return target_residual(problem, *model, p, with_jacobian, true);
    };
  };
  const newton_function on_family = family_function(true), free_family = family_function(false);
  // The first-order conditions in w = (x, mu): X(tf) - Xf = 0 and J^T mu - e_ell = 0.
  const auto kkt = [&](const vecx& w, bool with_jacobian) {
    newton_evaluation r;
    const vecx x = w.head(size), mu = w.tail(dim);
    if (!fits(length_plan_of(x, per, n), false)) {
      r.error = "a burn outside [0, tf] or of no length, or a coast shorter than min_coast_s";
      return r;
    }
    vecx residual;
    const matx j = full_jacobian(problem, *model, x, per, &residual);
    vecx gradient = vecx::Zero(size);
    gradient(size - 1) = 1;
    r.ok = true;
    r.residual.resize(dim + size);
    r.residual << residual, j.transpose() * mu - gradient;
    if (!with_jacobian) return r;
    r.jacobian = matx::Zero(dim + size, size + dim);
    r.jacobian.topLeftCorner(dim, size) = j;
    r.jacobian.bottomRightCorner(size, dim) = j.transpose();
    // d(J^T mu)/dx by central differences of the exact J (solve_fixed_free_length's
    // header: step 1e-4 rad, or half of n ell for a burn shorter than 2e-4 rad).
    for (int c = 0; c < size; ++c) {
      const double h = c == size - 1 ? std::min(1e-4, 0.5 * x(c)) : 1e-4;
      vecx plus = x, minus = x;
      plus(c) += h;
      minus(c) -= h;
      r.jacobian.block(dim, c, size, 1) =
          (full_jacobian(problem, *model, plus, per, nullptr) - full_jacobian(problem, *model, minus, per, nullptr))
              .transpose() *
          mu / (2 * h);
    }
    return r;
  };
  // Newton's stationarity tolerance 1e-9 (rad of n ell per rad along the family: J^T mu
  // is exact, so only rounding limits it). A point is accepted at 1e-6 (the descent's own
  // point where the polish is not kept, 5.9e-8 measured under 2 s): over the
  // probe's 0.01 rad, ell's first-order change is then at most 1e-8 rad (1e-5 s at n =
  // 1.05e-3 /s), and the probe checks that part against the rise directly.
  vecx tolerances(dim + size);
  tolerances << vecx::Constant(dim, options.position_tolerance_m), vecx::Constant(size, 1e-9);
  const newton_settings settings = family_settings(options);
  std::vector<fixed_plan> starts = extra_starts;
  const std::vector<fixed_plan> spread = fixed_plan_starts(problem, burns, min_burn_s);
  starts.insert(starts.end(), spread.begin(), spread.end());
  std::string last;
  bool found = false;
  // The starts stop once three of them have descended to the least length found (within
  // 1 ms: far below a thruster's timing, far above the 5e-6 s the descent resolves): on
  // the grid's fixed-steered settings (scripts/compare_answers.py --operations-grid's
  // min_burn_s 500 to 1500 s) every search whose least length was reached three times had
  // found it first (case C 25.4 under min_burn_s 900: 12 starts, all to 1315.57 s), and a
  // search with several minima (case C 50.9 under 500 s: 882.6, 948.2, 3002.7, 1112.0 and
  // then 842.0 s) reaches none of them three times. A measured rule, not a proof.
  constexpr double same_length_s = 1e-3;
  constexpr int enough_confirmations = 3;
  int confirmations = 0;
  for (fixed_plan start : starts) {
    if (confirmations >= enough_confirmations) break;
    if (static_cast<int>(start.burns.size()) != burns) continue;
    start.burn_s = std::max(start.burn_s, min_burn_s);
    if (!fits(start, true)) continue;
    ++out.starts_tried;
    const newton_outcome family = damped_newton(on_family, length_unknowns_of(start, per, n),
                                                vecx::Constant(dim, options.position_tolerance_m), settings);
    out.iterations += family.iterations;
    if (family.status != newton_status::converged) {
      last = "on the family: " + family.message;
      continue;
    }
    // Down the family: the direction of -grad(n ell) in J's null space (the translation
    // removed where it is a solution direction: family_directions), a step along it
    // brought back onto X(tf) = Xf by least-norm Newton, kept where ell fell; the step
    // doubled after a success (at most 0.2 rad), quartered after a failure, until ell's
    // slope along the family is below 1e-7 or the step below 1e-7 rad. The first step
    // 0.05 rad of n t (48 s at n = 1.05e-3 /s, a fraction of the coasts), the largest
    // 0.2 rad (how far one re-projection is asked to carry the plan; a step whose
    // re-projection fails is quartered); a slope of 1e-7 (rad of n ell per rad) moves
    // ell by 1e-9 rad (1e-6 s) over the probe's 0.01 rad, below the 5e-6 s the position
    // tolerance leaves of it, and a step of 1e-7 rad (1e-4 s) changes ell by less than
    // that; 400 steps (80 rad at the largest step, many revolutions of start time) bound
    // the loop. At a crossing of two branches of the family (two along-track burns a
    // whole orbit apart: J's rank falls by one) the null space holds both branches'
    // tangents and the projection picks the one along which ell falls.
    vecx x = family.unknowns;
    double h = 0.05;
    bool below_min = false;
    for (int step = 0; step < 400 && h > 1e-7; ++step) {
      const matx q = family_directions(full_jacobian(problem, *model, x, per, nullptr), per, burns);
      vecx d = -q * q.row(size - 1).transpose();
      if (!(d.norm() > 1e-7)) break;
      d.normalize();
      const newton_outcome next =
          damped_newton(free_family, x + h * d, vecx::Constant(dim, options.position_tolerance_m), settings);
      out.iterations += next.iterations;
      if (next.status == newton_status::converged && next.unknowns(size - 1) < x(size - 1)) {
        x = next.unknowns;
        h = std::min(2 * h, 0.2);
        if (x(size - 1) / n < min_burn_s) {
          below_min = true;
          break;
        }
      } else {
        // Pressed against a bound of the plans that fit (a burn leaving [0, tf] or a coast
        // below min_coast_s) by a step of at most 1e-3 rad (1 s of start time): the
        // first-order check below refuses such a point where ell still falls, wherever
        // along the last 1e-3 rad it stops (case B 25.4 under min_burn_s 900, whose six
        // descents all end there: the quartering on to 1e-7 rad cost 226 M instructions
        // for the whole solve against 214 M).
        if (next.status == newton_status::evaluation_failed && h <= 1e-3) break;
        h /= 4;
      }
    }
    if (below_min) {
      // The family passes min_burn_s: the held plan is on it, next to x.
      fixed_plan held = length_plan_of(x, per, n);
      held.burn_s = min_burn_s;
      const fixed_steering_outcome h_out =
          solve_fixed_steering(problem, options, burns, min_burn_s, min_coast_s, {held});
      out.iterations += h_out.iterations;
      if (h_out.converged) {
        const int iterations = out.iterations, starts_tried = out.starts_tried;
        static_cast<fixed_steering_outcome&>(out) = h_out;
        out.iterations = iterations;
        out.starts_tried = starts_tried;
        out.reached_min_burn = true;
        out.message = "down the family of free length from start " + std::to_string(starts_tried) +
                      " to min_burn_s, there held (" + h_out.message + ")";
        return out;
      }
      last = "the family passes min_burn_s, but the held plan next to it did not converge";
      continue;
    }
    const matx j = full_jacobian(problem, *model, x, per, nullptr);
    vecx gradient = vecx::Zero(size);
    gradient(size - 1) = 1;
    vecx w(size + dim);
    w << x, j.transpose().completeOrthogonalDecomposition().solve(gradient);
    // The first-order conditions polished by Newton from there, kept unless it lands
    // higher than twice what the position tolerance leaves of ell (tolerance /
    // |dX/d(n ell)|: the descent's point reaches the target only to it; measured under
    // 2 s, 5.5e-6 s of 2.75 s, the polish 5.55e-6 s higher, its stationarity 7.8e-11);
    // otherwise the descent's point and its least-squares mu.
    const newton_outcome stationary = damped_newton(kkt, w, tolerances, settings);
    out.iterations += stationary.iterations;
    const double ell_resolution = options.position_tolerance_m / j.col(size - 1).norm();
    if (stationary.status == newton_status::converged &&
        stationary.unknowns(size - 1) <= x(size - 1) + 2 * ell_resolution)
      w = stationary.unknowns;
    const newton_evaluation at = kkt(w, false);
    const double stationarity = at.ok ? at.residual.tail(size).lpNorm<Eigen::Infinity>() : INFINITY;
    if (!(stationarity <= 1e-6)) {
      last = "the descent stopped where ell still falls along the family (slope " + std::to_string(stationarity) +
             ": on a bound of [0, tf] or a coast?)";
      continue;
    }
    fixed_plan plan = length_plan_of(w.head(size), per, n);
    if (!(plan.burn_s >= min_burn_s - limit_slack_s)) {
      last = "the least length along the family, " + std::to_string(plan.burn_s) + " s, is below min_burn_s";
      continue;
    }
    const bool same_as_best = found && std::abs(plan.burn_s - out.plan.burn_s) <= same_length_s;
    if (same_as_best) ++confirmations;
    if (found && !(plan.burn_s < out.plan.burn_s)) continue;
    normalise_burns(plan, tf);
    plan.burn_s = std::max(plan.burn_s, min_burn_s);
    // The second-order test along the family (step 1e-2 rad: ell's rise ~ ell k''/2 1e-4,
    // 3e-4 s at 2.8 s, above the 5e-6 s the re-projection's position tolerance of 1e-5 m
    // leaves of ell at |dX/d ell| ~ 2 m/s).
    const std::vector<length_probe> probes = probe_length_family(problem, options, plan, 1e-2);
    bool rises = !probes.empty();
    for (const length_probe& p : probes) rises = rises && p.rise_s > 0 && p.asymmetry_s < p.rise_s;
    if (!rises) {
      last = "a stationary length that is not a minimum along the family";
      continue;
    }
    if (!same_as_best) confirmations = 1;  // a new least length, reached once
    found = true;
    out.plan = plan;
    out.multipliers = w.tail(dim);
    out.stationarity = stationarity;
    out.probes = probes;
    out.second_order_ok = true;
    out.message = "from start " + std::to_string(out.starts_tried) + " of those tried";
  }
  if (found) {
    const fixed_evaluation e = evaluate_fixed_plan(problem, *model, out.plan, false);
    out.roe_final_m = e.roe_final_m;
    out.mass_final_kg = e.mass_final_kg;
    out.converged = true;
    out.message = "the least of every start's (" + std::to_string(out.starts_tried) + " tried), " + out.message;
    return out;
  }
  std::ostringstream m;
  m << "no start of " << burns << " fixed-steered burns of a free length converged to a least length ("
    << out.starts_tried << " tried" << (last.empty() ? "" : "; last: " + last) << ")";
  out.message = m.str();
  return out;
}

std::optional<fixed_plan> fixed_plan_of(const solve_result& result, double duration_s) {
  if (!result.operations || result.operations->steering != "fixed_per_burn") return std::nullopt;
  const operations_report& o = *result.operations;
  const auto burns = burn_intervals_s(result, duration_s);
  if (burns.size() != o.fixed_alpha_rad.size() || burns.size() != o.fixed_beta_rad.size()) return std::nullopt;
  fixed_plan p;
  p.burn_s = o.fixed_burn_s;
  for (std::size_t j = 0; j < burns.size(); ++j)
    p.burns.push_back({burns[j][0], o.fixed_alpha_rad[j], o.fixed_beta_rad[j]});
  return p;
}

namespace {

std::string figure(double v) {
  std::ostringstream out;
  out.precision(3);
  out << v;
  return out.str();
}

}  // namespace

bool apply_fixed_steering(const transfer_problem& problem, const solver_options& options,
                          const operations_options& operations, double needed_burn_s, double best_final_mass_kg,
                          solve_result& result, operations_report& report, std::string& why) {
  const double min_burn = operations.min_burn_s;
  const double flow = problem.thrust_N / problem.exhaust_velocity_mps;
  const double tf = problem.duration_s;
  if (!(min_burn > 0)) return false;  // nothing is held at a minimum: nothing to say
  // At most 64 burns (the Newton system's size grows as 3 k; near the free drift a few
  // burns do), and only where the dual bound's burn time is a number.
  constexpr int largest_burn_count = 64;
  if (!(needed_burn_s / min_burn <= largest_burn_count)) {
    why = "fixed steering needs more than " + std::to_string(largest_burn_count) + " burns of min_burn_s: not tried";
    return false;
  }
  // Burns fewer than needed_burn_s / min_burn_s cannot reach the target (every plan burns
  // at least needed_burn_s); one burn has 2 (planar) or 3 unknowns for 4 or 6 equations.
  const int first = std::max(2, static_cast<int>(std::ceil(needed_burn_s / min_burn)));
  // k + 1 held burns tried up to 6 (18 unknowns in 3-D): the near-drift cases need 2 or
  // 3 (scripts/near-drift-operations.sh: 30 of its 31 converged rows have 2 burns, one 3).
  constexpr int most_burns = 6;
  const auto unconstrained_burns = burn_intervals_s(result, tf);
  // Cheaper than the cheapest primer-steered plan (1e-12 relative: the masses' rounding;
  // an equal plan is not replaced), and with mass left.
  const auto cheaper = [&](double burn_time_s) {
    const double final_mass = problem.mass_kg - flow * burn_time_s;
    return final_mass > 0 && final_mass > best_final_mass_kg * (1 + 1e-12);
  };
  // First k burns held at min_burn_s; where none converges, k burns of a free length
  // (their least length along the family of k-burn plans) and k + 1 burns held, the
  // cheaper kept (k + 1 held only where the free length costs more than they would).
  std::vector<std::string> tried;
  fixed_steering_outcome found;
  fixed_length_outcome free_length;
  bool free_chosen = false;
  if (!cheaper(first * min_burn)) {
    why = "a primer-steered plan is as cheap as " + std::to_string(first) + " fixed-steered burns";
    return false;
  }
  found = solve_fixed_steering(problem, options, first, min_burn, operations.min_coast_s,
                               fixed_plan_starts_from(problem, result.lambda0, unconstrained_burns, first, min_burn));
  if (!found.converged) {
    why = found.message;
    tried.push_back(std::to_string(first) + " burns of min_burn_s: " + found.message);
    free_length =
        solve_fixed_free_length(problem, options, first, min_burn, operations.min_coast_s,
                                fixed_plan_starts_from(problem, result.lambda0, unconstrained_burns, first, min_burn));
    const double free_time_s = first * free_length.plan.burn_s;
    if (free_length.converged && free_length.reached_min_burn) {
      found = free_length;  // the held plan, reached down the family
      tried.push_back(std::to_string(first) + " burns of a free length: " + free_length.message);
    } else {
      if (free_length.converged)
        tried.push_back(std::to_string(first) + " burns of a free length: " + figure(free_length.plan.burn_s) +
                        " s each, " + figure(free_time_s) + " s in all");
      else
        tried.push_back(std::to_string(first) + " burns of a free length: " + free_length.message);
      const int next = first + 1;
      const bool next_worth =
          next <= most_burns && cheaper(next * min_burn) && (!free_length.converged || next * min_burn < free_time_s);
      fixed_steering_outcome held_next;
      if (next_worth) {
        held_next =
            solve_fixed_steering(problem, options, next, min_burn, operations.min_coast_s,
                                 fixed_plan_starts_from(problem, result.lambda0, unconstrained_burns, next, min_burn));
        tried.push_back(std::to_string(next) + " burns of min_burn_s: " +
                        (held_next.converged ? figure(next * min_burn) + " s in all" : held_next.message));
        if (!held_next.converged) why = held_next.message;
      } else if (free_length.converged) {
        tried.push_back(std::to_string(next) + " burns of min_burn_s, " + figure(next * min_burn) +
                        " s, not tried: no cheaper");
      }
      if (held_next.converged) {
        found = held_next;
      } else if (free_length.converged && cheaper(free_time_s) && free_length.plan.burn_s <= operations.max_burn_s) {
        found = free_length;
        free_chosen = true;
      }
    }
  }
  if (!found.converged) return false;
  // Burns in order with a coast between each two: the switch list must increase, and the
  // Newton's 1e-6 s slack on min_coast_s could let two touch where min_coast_s is 0.
  for (std::size_t j = 1; j < found.plan.burns.size(); ++j)
    if (!(found.plan.burns[j].start_s > found.plan.burns[j - 1].start_s + found.plan.burn_s)) {
      why = "the fixed-steered burns touch or overlap";
      return false;
    }
  const fixed_plan& plan = found.plan;
  const double burn_s = plan.burn_s;
  const int k = static_cast<int>(plan.burns.size());
  const double gap_unconstrained = result.optimality_gap;

  // The plan replaces the result: its burns as switches (a burn from t = 0 starts on, one
  // ending at tf ends there). Kept to restore where the plan fails its checks while a
  // primer-steered plan exists (that plan then stands).
  const solve_result result_before = result;
  const operations_report report_before = report;
  result.lambda0 = vec6::Constant(NAN);
  result.lambda_m0 = NAN;
  result.switch_times_s.clear();
  result.thrust_on_at_start = plan.burns.front().start_s <= 0;
  for (const fixed_burn& b : plan.burns) {
    if (b.start_s > 0) result.switch_times_s.push_back(b.start_s);
    if (b.start_s + burn_s < tf) result.switch_times_s.push_back(b.start_s + burn_s);
  }
  result.schedule_prescribed = true;
  result.singular_arc = false;
  result.final_mass_kg = found.mass_final_kg;
  result.propellant_kg = problem.mass_kg - found.mass_final_kg;
  result.delta_v_mps = problem.exhaust_velocity_mps * std::log(problem.mass_kg / found.mass_final_kg);
  result.burn_time_s = k * burn_s;
  result.burn_arcs = k;
  result.terminal_error_vector_m = found.roe_final_m - problem.roe_final_m;
  result.terminal_error_m = result.terminal_error_vector_m.head(problem.dimension).lpNorm<Eigen::Infinity>();
  result.optimality_gap = (result.delta_v_mps - result.dual_bound_mps) / result.delta_v_mps;
  result.status = solve_status::converged;  // provisionally: burn_intervals_s reads converged plans only

  report.solved = true;
  report.steering = "fixed_per_burn";
  report.fixed_burn_s = burn_s;
  report.fixed_alpha_rad.clear();
  report.fixed_beta_rad.clear();
  for (const fixed_burn& b : plan.burns) {
    report.fixed_alpha_rad.push_back(b.alpha_rad);
    report.fixed_beta_rad.push_back(b.beta_rad);
  }
  report.penalty_mps = result.delta_v_mps - report.delta_v_unconstrained_mps;
  // What is proven (the least burn time of k or more burns), and what was done about
  // fewer burns.
  std::ostringstream d;
  if (free_chosen)
    d << k << " burns of " << figure(burn_s) << " s, a free length above min_burn_s (" << min_burn
      << " s), each in a fixed RTN direction: the least length along the family of " << k
      << "-burn fixed-steered plans from the starts tried (stationary and rising on both sides along it: a local"
      << " minimum, not proven the least of every " << k << "-burn plan), cheaper than " << k + 1
      << " burns of min_burn_s";
  else
    d << k << " burns of min_burn_s (" << burn_s << " s), each in a fixed RTN direction: the least burn time of any"
      << " plan of " << k << " or more burns of at least min_burn_s";
  if (!tried.empty()) {
    d << " (tried:";
    for (std::size_t i = 0; i < tried.size(); ++i) d << (i ? "; " : " ") << tried[i];
    d << ")";
  }
  std::ostringstream fewer;
  fewer << "fewer burns: ";
  if (first > 2)  // (first - 1) min_burn_s < needed_burn_s: the reason first was chosen
    fewer << first - 1 << " of min_burn_s cannot burn the " << figure(needed_burn_s) << " s every plan needs; ";
  if (k > first && free_length.converged)
    fewer << first << " of a free length burn " << figure(first * free_length.plan.burn_s) << " s; ";
  fewer << (best_final_mass_kg == -INFINITY ? "no primer-steered structure converged"
                                            : "the primer-steered plan found costs more")
        << " (the unconstrained optimum's short burns stretched or removed); one burn has "
        << (problem.planar() ? "3 unknowns (start, length, alpha) for 4"
                             : "4 unknowns (start, length, alpha, beta) for 6")
        << " equations";
  // The bound every plan under the limits meets: at least one burn of min_burn_s, and at
  // least the burn time the dual bound implies.
  const double least_s = std::max(needed_burn_s, min_burn);
  std::ostringstream bound;
  bound << "every plan under the limits burns at least max(" << figure(needed_burn_s) << " s the dual bound implies, "
        << min_burn << " s of one burn) = " << figure(least_s) << " s: this plan's " << figure(k * burn_s) << " s is "
        << figure(k * burn_s / least_s) << " times that";
  report.decisions = {d.str(), fewer.str(), bound.str()};
  report.active.clear();
  // Each burn held at min_burn_s. Its multiplier, the propellant saved per second the
  // limit were relaxed: T/c, the mass flow (the target lies inside what the held burns
  // reach, so its costates are zero and the burn's length is all the cost); >= 0. A free
  // length above min_burn_s holds no limit (its multiplier is zero: no entry).
  const auto burns = burn_intervals_s(result, tf);
  for (std::size_t j = 0; j < burns.size() && !free_chosen; ++j) {
    active_constraint c;
    c.kind = "min_burn";
    c.arc = 2 * static_cast<int>(j) + (result.thrust_on_at_start ? 0 : 1);
    c.start_s = burns[j][0];
    c.end_s = burns[j][1];
    c.limit_s = burn_s;
    c.multiplier_kg_per_s = flow;
    c.sign_ok = true;
    report.active.push_back(c);
  }
  report.max_free_switching = NAN;  // no switch is free: no switching function steers it

  // Its checks: the primer law's do not apply (no costates), these replace them.
  std::vector<std::string>& checks = report.fixed_steering_checks;
  checks = {"lambda_m(tf) = 1, the primer alignment and the sign of S on arcs: not applicable (fixed steering)"};
  // Limits: every burn exactly the plan's length (to 1e-6 s), that at least min_burn_s,
  // inside [0, tf], every coast between two at least min_coast_s.
  report.max_limit_violation_s = std::max({0.0, min_burn - burn_s, burn_s - operations.max_burn_s});
  bool limits_ok = static_cast<int>(burns.size()) == k;
  for (std::size_t j = 0; j < burns.size(); ++j) {
    report.max_limit_violation_s = std::max(report.max_limit_violation_s, std::abs(burns[j][1] - burns[j][0] - burn_s));
    if (j > 0)
      report.max_limit_violation_s =
          std::max(report.max_limit_violation_s, operations.min_coast_s - (burns[j][0] - burns[j - 1][1]));
  }
  limits_ok = limits_ok && report.max_limit_violation_s <= limit_slack_s;
  checks.push_back(std::string(free_chosen
                                   ? "burns of " + figure(burn_s) + " s (at least min_burn_s, at most max_burn_s)"
                                   : "burns of min_burn_s") +
                   " and coasts of at least min_coast_s: largest violation " + figure(report.max_limit_violation_s) +
                   " s, " + (limits_ok ? "ok" : "FAILS"));
  // A free length's optimality along its family (solve_fixed_free_length): J^T mu =
  // grad(n ell) to 1e-6 (its tolerance there), and ell rising on both sides of every
  // direction of the family by more than its first-order part.
  bool length_ok = true;
  if (free_chosen) {
    double least_rise = INFINITY, worst_asymmetry = 0;
    for (const length_probe& probe : free_length.probes) {
      least_rise = std::min(least_rise, probe.rise_s);
      worst_asymmetry = std::max(worst_asymmetry, probe.asymmetry_s);
    }
    length_ok = free_length.second_order_ok && free_length.stationarity <= 1e-6;
    checks.push_back("the free length's least along its family: |J^T mu - grad(n ell)| " +
                     figure(free_length.stationarity) + " (mu " + figure(free_length.multipliers.norm()) +
                     " /m); at 0.01 rad along each of its " + std::to_string(free_length.probes.size()) +
                     " directions ell rises by at least " + figure(least_rise) + " s, its first-order part at most " +
                     figure(worst_asymmetry) + " s; min_burn_s inactive (" + figure(burn_s - min_burn) +
                     " s above it, multiplier 0), " + (length_ok ? "ok" : "FAILS"));
  }
  // Direction and full thrust: the burn table (what every export reads) flown on its own.
  result.operations = report;  // (what fixed_plan_of reads: the records follow the fixed steering)
  const burn_table_check table = check_burn_table(problem, options, plan, result);
  const bool steering_ok = table.ok;
  checks.push_back(table.line);
  // The target, by the quadrature and by the independent Runge-Kutta flight.
  const auto model = problem.planner();
  const fixed_evaluation flown = integrate_fixed_plan(problem, *model, plan);
  verification_report v;
  v.terminal_error_m = result.terminal_error_m;
  v.independent_terminal_error_m =
      (flown.roe_final_m - problem.roe_final_m).head(problem.dimension).lpNorm<Eigen::Infinity>();
  v.independent_terminal_allowance_m = 0;
  v.mass_costate_error = NAN;
  v.independent_mass_costate_error = NAN;
  v.min_switching_on_burn = NAN;
  v.max_switching_on_coast = NAN;
  v.switching_scale = NAN;
  v.max_primer_angle_rad = NAN;
  v.independent_primer_angle_rad = NAN;
  v.max_switch_residual_s = NAN;
  v.independent_switch_count = static_cast<int>(result.switch_times_s.size());
  v.terminal_ok = v.terminal_error_m <= options.accept_terminal_error_m &&
                  v.independent_terminal_error_m <= options.accept_terminal_error_m;
  // The Runge-Kutta flight's mass against the plan's: the same T/c k min_burn_s (RK4 is
  // exact for a linear mass; the flight's rounding, at least 1e-12 relative, as above).
  const bool mass_ok =
      std::abs(flown.mass_final_kg - found.mass_final_kg) <= std::max(1e-12 * problem.mass_kg, flown.mass_rounding_kg);
  checks.push_back("target: " + figure(v.terminal_error_m) + " m (quadrature), " +
                   figure(v.independent_terminal_error_m) + " m (Runge-Kutta flight), final mass " +
                   (mass_ok ? "the same" : "DIFFERS") + ", " + (v.terminal_ok && mass_ok ? "ok" : "FAILS"));
  // Not below the unconstrained optimum (1e-5 relative: its terminal tolerance, 1e-5 m of
  // a change of metres) nor below the certified bound.
  const bool delta_v_ok = result.delta_v_mps >= report.delta_v_unconstrained_mps * (1 - 1e-5) &&
                          !(result.delta_v_mps < result.dual_bound_mps);
  checks.push_back("delta-v " + figure(result.delta_v_mps) + " m/s >= the unconstrained " +
                   figure(report.delta_v_unconstrained_mps) + " m/s and the dual bound " +
                   figure(result.dual_bound_mps) + " m/s: " + (delta_v_ok ? "ok" : "FAILS"));
  bool windows_ok = true;
  if (operations.duty_cycle) {
    report.max_window_on_s = max_window_on_time_s(burns, operations.duty_cycle->window_s, tf);
    windows_ok = report.max_window_on_s <= operations.duty_cycle->max_on_s + limit_slack_s;  // as the limits
    checks.push_back("duty cycle: " + figure(report.max_window_on_s) + " s in the fullest window, " +
                     (windows_ok ? "ok" : "FAILS"));
  }
  // The primer law's checks that do not apply pass vacuously (their figures NaN, the
  // check list above says so); switching_ok carries the limits and the steering.
  v.mass_costate_ok = true;
  v.primer_ok = true;
  v.switching_ok = limits_ok && length_ok && steering_ok && windows_ok && mass_ok && delta_v_ok;
  v.gap_ok = gap_unconstrained <= options.accept_optimality_gap;
  result.checks = v;
  std::ostringstream message;
  if (v.all_ok()) {
    result.status = solve_status::converged;
    result.termination = termination_type::converged;
    message << "converged under the operations constraints: " << k << " fixed-steered burns of "
            << (free_chosen ? figure(burn_s) + " s, a free length" : std::string("min_burn_s")) << " (" << found.message
            << "); every check passed";
    why.clear();
  } else {
    result.status = solve_status::failed;
    result.termination = termination_type::verification_failed;
    message << "operations: the fixed-steered plan fails:";
    for (const auto& c : checks)
      if (c.find("FAILS") != std::string::npos) message << " " << c << ";";
    if (!v.gap_ok) message << " the unconstrained gap";
    if (best_final_mass_kg > -INFINITY) {
      result = result_before;
      report = report_before;
      why = message.str();
      return false;
    }
  }
  result.message = message.str();
  report.message = result.message;
  result.iterations += found.iterations;
  return true;
}

}  // namespace roeopt
