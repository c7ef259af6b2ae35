// The Odeint propagation of the shooting map: the state, mass and mass costate with
// their variational equations (eq. 140), integrated by Dormand-Prince with the switches
// located as events. It is the independent cross-check of the semi-analytic
// quadratures (ocp/burn_quadrature.cpp), and the smoothing homotopy's propagation.
#include <algorithm>
#include <array>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "ocp/shooting.hpp"
#include "ocp/shooting_detail.hpp"

namespace roeopt {
namespace {

namespace odeint = boost::numeric::odeint;
using namespace shooting_detail;

// Integrated state: y = [X~ (6), m~, lambda_m, Y (8 x 7, row-major)], Y = dy/du
// (the layout of shooting_detail::sensitivity_matrix).
constexpr int full_size = base_size + base_size * param_size;
// Without the Jacobian only the base state is integrated: 8 components instead of 64.
template <bool Jac>
using state_of = std::array<double, Jac ? full_size : base_size>;
using sens_map = Eigen::Map<sensitivity_matrix>;
using const_sens_map = Eigen::Map<const sensitivity_matrix>;
using vec8 = Eigen::Matrix<double, base_size, 1>;

// Non-dimensional model quantities at tau = n t: the primer terms, and the thrust and
// mass-rate scales.
struct scaled_model : primer_terms {
  double thrust_scale;  // (T/m0) / (n^2 L)
  double kappa;         // mass-rate scale
  // The piece of the thrust availability the current step lies in (null: nu = 1, and
  // for the smoothed map, which evaluates nu wherever it is): the steps never cross an
  // edge of nu, so the right-hand side is smooth on each.
  const thrust_availability::piece* piece = nullptr;
  const thrust_availability* availability = nullptr;  // the smoothed map's nu

  double nu(double tau) const {
    if (piece) return piece->value(tau / n);
    return availability ? availability->at(tau / n) : 1.0;
  }

  // B^ = n B(t) (6 x 3) and G^ = n B(t)^T Phi(0, t)^T (3 x 6): the primer is (m0/c) G^ w
  // (lambda(t) = Phi(0, t)^T lambda(0), eq. 121).
  void matrices(double tau, mat63& scaled_control, mat36& scaled_primer_map) const {
    const double t = tau / n;
    scaled_control = n * model->control_matrix(t);
    scaled_primer_map = scaled_control.transpose() * model->transition(0.0, t).transpose();
  }
  template <class Sensitivities>
  row7 switching_gradient(const Sensitivities& sy, const mat36& scaled_primer_map, const vec3& unit_primer,
                          double primer_norm, double scaled_mass) const {
    return primer_terms::switching_gradient(sy.row(idx_mass), sy.row(idx_lambda_m), scaled_primer_map, unit_primer,
                                            primer_norm, scaled_mass);
  }
  // c S = |q| / m~ - lambda_m (eq. 124 times c).
  double switching(double tau, double scaled_mass, double lambda_m) const {
    return primer(tau).norm() / scaled_mass - lambda_m;
  }
  // Right-hand side of the state (and, with the Jacobian, the variational equations, eq. 140)
  // on a burn (on) or coast arc of the bang-bang control.
  template <class State>
  void rhs(const State& y, State& dy, double tau, bool on) const {
    rhs_throttled(y, dy, tau, on ? nu(tau) : 0.0, 0.0);
  }

  // The same with the thrust scaled by a throttle: `level` (0 or 1 on the arcs of the
  // bang-bang control) when width == 0, else the smoothed throttle sigma(cS / width),
  // sigma the logistic function, of the smoothing homotopy (see evaluate_smoothed).
  template <class State>
  void rhs_throttled(const State& y, State& dy, double tau, double level, double width) const {
    constexpr bool jac = std::tuple_size<State>::value == full_size;
    std::fill(dy.begin(), dy.end(), 0.0);
    // A^ = A / n; a varying A (the J2 plant of an eccentric chief) at this time, densely.
    mat6 scaled_a;
    if (model->state_matrix_varies()) {
      scaled_a = model->state_matrix_at(tau / n) / n;
      for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) dy[i] += scaled_a(i, j) * y[j];
    } else {
      for (const auto& e : model->scaled_state_entries()) dy[e.row] += e.value * y[e.col];
    }
    const double scaled_mass = y[idx_mass];
    mat63 scaled_control;
    mat36 scaled_primer_map;
    vec3 unit_primer = vec3::Zero();
    double primer_norm = 0;
    double throttle = level, throttle_rate = 0;  // throttle_rate = d throttle / d(cS)
    if (level != 0 || width > 0) {
      matrices(tau, scaled_control, scaled_primer_map);
      const vec3 q = scaled_primer_map * w;
      primer_norm = q.norm();
      if (primer_norm > 0) unit_primer = q / primer_norm;
      if (width > 0) {
        // Logistic in cS / width, written so that exp never overflows.
        const double x = (primer_norm / scaled_mass - y[idx_lambda_m]) / width;
        const double e = std::exp(-std::abs(x));
        throttle = x >= 0 ? 1.0 / (1.0 + e) : e / (1.0 + e);
        throttle_rate = throttle * (1.0 - throttle) / width;
        if (availability) {  // nu T_max available: the throttle and its rate scale by nu
          const double available = nu(tau);
          throttle *= available;
          throttle_rate *= available;
        }
      }
      const vec6 accel = (throttle * thrust_scale / scaled_mass) * (scaled_control * unit_primer);
      for (int i = 0; i < 6; ++i) dy[i] += accel(i);
      dy[idx_mass] = -kappa * throttle;
      dy[idx_lambda_m] = throttle * kappa * primer_norm / (scaled_mass * scaled_mass);
    }
    if constexpr (jac) {
      const_sens_map sy(y.data() + base_size);
      sens_map sdy(dy.data() + base_size);
      if (model->state_matrix_varies())
        sdy.topRows<6>() += scaled_a * sy.topRows<6>();
      else
        for (const auto& e : model->scaled_state_entries()) sdy.row(e.row) += e.value * sy.row(e.col);
      if (throttle != 0 && primer_norm > 0) {
        // d(accel)/dm~ times dm~/du
        const vec6 daccel_dm =
            (-throttle * thrust_scale / (scaled_mass * scaled_mass)) * (scaled_control * unit_primer);
        sdy.topRows<6>() += daccel_dm * sy.row(idx_mass);
        // d(accel)/dw: thrust_scale/m~ B^ (I - q^ q^T)/|q| G^
        const Eigen::Matrix3d proj =
            (Eigen::Matrix3d::Identity() - unit_primer * unit_primer.transpose()) / primer_norm;
        sdy.topLeftCorner<6, 6>() +=
            (throttle * thrust_scale / scaled_mass) * (scaled_control * proj * scaled_primer_map);
        // lambda_m' = kappa |q| / m~^2
        sdy.row(idx_lambda_m) +=
            (-2.0 * throttle * kappa * primer_norm / (scaled_mass * scaled_mass * scaled_mass)) * sy.row(idx_mass);
        sdy.row(idx_lambda_m).head<6>() +=
            (throttle * kappa / (scaled_mass * scaled_mass)) * (unit_primer.transpose() * scaled_primer_map);
      }
      if (throttle_rate != 0 && primer_norm > 0) {
        // The throttle's own sensitivity: f_full (d throttle/d cS) (dcS/dy Y + dcS/du).
        vec8 full_thrust_rate = vec8::Zero();
        full_thrust_rate.head<6>() = (thrust_scale / scaled_mass) * (scaled_control * unit_primer);
        full_thrust_rate(idx_mass) = -kappa;
        full_thrust_rate(idx_lambda_m) = kappa * primer_norm / (scaled_mass * scaled_mass);
        sdy += full_thrust_rate *
               (throttle_rate * switching_gradient(sy, scaled_primer_map, unit_primer, primer_norm, scaled_mass));
      }
    }
  }

  // f for the base state only (for the jump at a switch).
  template <class State>
  vec8 base_rhs(const State& y, double tau, bool on) const {
    state_of<false> yb, dy;
    std::copy_n(y.begin(), base_size, yb.begin());
    rhs(yb, dy, tau, on);
    vec8 f;
    for (int i = 0; i < base_size; ++i) f(i) = dy[i];
    return f;
  }
};

// The smoothing homotopy's system: the throttle is sigma(cS / width) everywhere.
template <bool Jac>
struct smoothed_functor {
  const scaled_model* sm;
  double width;
  void operator()(const state_of<Jac>& y, state_of<Jac>& dy, double tau) const {
    sm->rhs_throttled(y, dy, tau, 0.0, width);
  }
};

template <bool Jac>
struct system_functor {
  const scaled_model* sm;
  const bool* on;
  void operator()(const state_of<Jac>& y, state_of<Jac>& dy, double tau) const { sm->rhs(y, dy, tau, *on); }
};

// Before a step of evaluate_integrated's propagations: the step may not cross an edge
// of nu (it is shortened to end there), and the right-hand side takes nu from the piece
// the step lies in. Returns the edge the step may reach (+infinity without one).
template <class Stepper>
double limit_to_edge(Stepper& stepper, const availability_view& nu, scaled_model& sm) {
  if (!nu.active()) return std::numeric_limits<double>::infinity();
  const double tau = stepper.current_time();
  const double edge = nu.next_edge(tau);
  sm.piece = nu.piece_from(tau);
  if (tau + stepper.current_time_step() > edge) stepper.initialize(stepper.current_state(), tau, edge - tau);
  return edge;
}
// After a step that was to reach `edge`: a step that ended within rounding of it is
// restarted exactly there, so that the next one starts on the later piece.
template <class Stepper>
void settle_on_edge(Stepper& stepper, double edge) {
  const double tau = stepper.current_time();
  if (std::isfinite(edge) && tau != edge && std::abs(tau - edge) <= 1e-12 * std::max(1.0, std::abs(edge)))
    stepper.initialize(stepper.current_state(), edge, std::max(stepper.current_time_step(), 1e-6));
}

// One step of the dense-output stepper, its interval in `span`, counted against a budget
// shared by the steps of one propagation. False, with `error` set, if the budget runs
// out, the stepper throws or the mass falls below min_scaled_mass.
template <class Stepper, class System>
bool bounded_step(Stepper& stepper, const System& sys, int& steps_left, std::pair<double, double>& span,
                  std::string& error) {
  if (--steps_left < 0) {
    error = "integration exceeded the step limit";
    return false;
  }
  try {
    span = stepper.do_step(sys);
  } catch (const std::exception& e) {
    error = std::string("integration failed: ") + e.what();
    return false;
  }
  if (!(stepper.current_state()[idx_mass] > min_scaled_mass)) {
    error = mass_exhausted;
    return false;
  }
  return true;
}

// Steps the dense-output stepper until it has passed tau_end (for calc_state there),
// counting steps against a budget shared by the calls of one propagation. False, with
// `error` set, if the budget runs out or the stepper throws.
template <class Stepper, class System>
bool step_past(Stepper& stepper, const System& sys, double tau_end, int& steps_left, std::string& error) {
  std::pair<double, double> span;
  while (stepper.current_time() < tau_end)
    if (!bounded_step(stepper, sys, steps_left, span, error)) return false;
  return true;
}
// The same with the steps kept off nu's edges (limit_to_edge): the structured map.
template <class Stepper, class System>
bool step_past(Stepper& stepper, const System& sys, double tau_end, int& steps_left, std::string& error,
               const availability_view& nu, scaled_model& sm) {
  std::pair<double, double> span;
  while (stepper.current_time() < tau_end) {
    const double edge = limit_to_edge(stepper, nu, sm);
    if (!bounded_step(stepper, sys, steps_left, span, error)) return false;
    settle_on_edge(stepper, edge);
  }
  return true;
}

// The state at t = 0: X0 / L, m~ = 1, lambda_m0, and Y = d y / du with only
// d lambda_m(0) / d lambda_m0 = 1.
template <class State>
State initial_state(const transfer_problem& problem, double length, double lambda_m0) {
  State y{};
  for (int i = 0; i < 6; ++i) y[i] = problem.roe_initial_m(i) / length;
  y[idx_mass] = 1.0;
  y[idx_lambda_m] = lambda_m0;
  if constexpr (std::tuple_size<State>::value == full_size) sens_map(y.data() + base_size)(idx_lambda_m, 6) = 1.0;
  return y;
}

// The thrust at t = 0 (m~ = 1): on if S > 0 there, or if S = 0 and S is growing.
bool thrust_on_at_start(const scaled_model& sm, double lambda_m0) {
  const double s0 = sm.switching(0.0, 1.0, lambda_m0);
  return s0 > 0 || (s0 == 0 && sm.switching_rate(0.0, 1.0) > 0);
}

// The requested samples of evaluate_integrated.
template <class State>
class integrated_samples : public sample_sink {
 public:
  integrated_samples(const scaled_model& sm, const transfer_problem& problem, double length,
                     const std::vector<double>& sample_times_s, const shooting_problem::sample_observer& observer,
                     shooting_evaluation& out)
      : sample_sink(sample_times_s, observer, out), m_sm(sm), m_problem(problem), m_length(length) {}

  // The samples up to `until` (excluded unless inclusive), on the current arc (thrust
  // `on`), with the state at tau from state_at(tau, state).
  template <class StateAt>
  void emit(double until, bool inclusive, bool on, const StateAt& state_at) {
    const double n = m_sm.n;
    while (pending()) {
      const double tau_s = next_time_s() * n;
      if (tau_s > until || (!inclusive && tau_s == until)) break;
      State ys;
      state_at(std::max(tau_s, 0.0), ys);
      propagated_sample ps;
      ps.t_s = next_time_s();
      for (int i = 0; i < 6; ++i) ps.roe_m(i) = ys[i] * m_length;
      ps.mass_kg = ys[idx_mass] * m_problem.mass_kg;
      ps.lambda_m = ys[idx_lambda_m];
      ps.thrust_on = on;
      if (m_problem.thrust_restricted()) {
        ps.availability = m_problem.availability->at(ps.t_s);
        ps.thrust_on = on && ps.availability > 0;
      }
      set_primer(ps, m_sm.primer(std::max(tau_s, 0.0)), m_problem);
      take(ps);
    }
  }

 private:
  const scaled_model& m_sm;
  const transfer_problem& m_problem;
  double m_length;
};

// Sensitivity jump at a switch at `root` (model.md sec. 5), yr the state there, `on` the
// arc before it: Y+ = Y- + (f- - f+) dts/du, with dts/du = -(dS/dy Y- + dS/du) / (dS/dtau).
void jump_sensitivities(const scaled_model& sm, double root, bool on, state_of<true>& yr) {
  const double scaled_mass = yr[idx_mass];
  mat63 scaled_control;
  mat36 scaled_primer_map;
  sm.matrices(root, scaled_control, scaled_primer_map);
  const vec3 q = scaled_primer_map * sm.w;
  const double primer_norm = q.norm();
  const double sdot = sm.switching_rate(root, scaled_mass);
  if (primer_norm > 0 && sdot != 0) {
    sens_map sy(yr.data() + base_size);
    const row7 dts_du =
        -sm.switching_gradient(sy, scaled_primer_map, vec3(q / primer_norm), primer_norm, scaled_mass) / sdot;
    const vec8 jump = sm.base_rhs(yr, root, on) - sm.base_rhs(yr, root, !on);
    sy += jump * dts_du;
  }
}

// The terminal residual and Jacobian from an integrated state.
template <class State>
void fill_terminal(const State& ys, const transfer_problem& problem, double length, shooting_evaluation& out) {
  vec6 roe;
  for (int i = 0; i < 6; ++i) roe(i) = ys[i];
  if constexpr (std::tuple_size<State>::value == full_size) {
    const sensitivity_matrix sy = const_sens_map(ys.data() + base_size);
    shooting_detail::fill_terminal(roe, ys[idx_mass], ys[idx_lambda_m], &sy, problem, length, out);
  } else {
    shooting_detail::fill_terminal(roe, ys[idx_mass], ys[idx_lambda_m], nullptr, problem, length, out);
  }
}

}  // namespace

shooting_problem::shooting_problem(const transfer_problem& problem, const integration_settings& settings)
    : m_problem(problem), m_settings(settings) {
  problem.validate();
  m_model = problem.planner();
  const double n = m_model->mean_motion();
  const vec6 d = problem.required_change();
  m_length_scale_m = std::max({problem.roe_initial_m.lpNorm<Eigen::Infinity>(),
                               problem.roe_final_m.lpNorm<Eigen::Infinity>(), d.lpNorm<Eigen::Infinity>(), 1.0});
  m_thrust_scale = problem.initial_accel_mps2() / (n * n * m_length_scale_m);
  m_mass_rate_scale = problem.thrust_N / (problem.exhaust_velocity_mps * problem.mass_kg * n);
  m_costate_scale = problem.mass_kg * n / problem.exhaust_velocity_mps;
  m_tau_final = n * problem.duration_s;
  m_availability = std::make_shared<const availability_view>(problem, n);
}

vecx shooting_problem::unknowns_from_costates(const shooting_costates& costates) const {
  const int nd = m_problem.dimension;
  vecx unknowns(nd + 1);
  unknowns.head(nd) = costates.lambda0.head(nd) / m_costate_scale;
  unknowns(nd) = costates.lambda_m0;
  return unknowns;
}

shooting_costates shooting_problem::costates_from_unknowns(const vecx& unknowns) const {
  const int nd = m_problem.dimension;
  shooting_costates c;
  c.lambda0.head(nd) = unknowns.head(nd) * m_costate_scale;
  c.lambda_m0 = unknowns(nd);
  return c;
}

double shooting_problem::switching_function(const shooting_costates& costates, double t_s, double mass_kg,
                                            double lambda_m) const {
  const vec3 p = m_model->primer_map(t_s) * costates.lambda0;
  return p.norm() / mass_kg - lambda_m / m_problem.exhaust_velocity_mps;
}

shooting_evaluation shooting_problem::evaluate_integrated(const vecx& unknowns, bool with_jacobian,
                                                          const std::vector<double>& sample_times_s,
                                                          const sample_observer& observer) const {
  return with_jacobian ? integrated_impl<true>(unknowns, sample_times_s, observer)
                       : integrated_impl<false>(unknowns, sample_times_s, observer);
}

template <bool with_jacobian>
shooting_evaluation shooting_problem::integrated_impl(const vecx& unknowns, const std::vector<double>& sample_times_s,
                                                      const sample_observer& observer) const {
  using state_type = state_of<with_jacobian>;
  shooting_evaluation out;
  const int nd = m_problem.dimension;
  if (!finite_unknowns(unknowns, nd, out.error)) return out;
  const double n = m_model->mean_motion();
  scaled_model sm{{m_model.get(), n, vec6::Zero()}, m_thrust_scale, m_mass_rate_scale};
  sm.w.head(nd) = unknowns.head(nd);
  const double lambda_m0 = unknowns(nd);
  const double length = m_length_scale_m;

  state_type y = initial_state<state_type>(m_problem, length, lambda_m0);

  const double tau_f = m_tau_final;
  bool on = thrust_on_at_start(sm, lambda_m0);
  out.thrust_on_at_start = on;

  auto stepper = odeint::make_dense_output(m_settings.abs_tol, m_settings.rel_tol, m_settings.max_step_rad,
                                           odeint::runge_kutta_dopri5<state_type>());
  system_functor<with_jacobian> sys{&sm, &on};
  stepper.initialize(y, 0.0, std::min(0.01, tau_f));

  integrated_samples<state_type> samples(sm, m_problem, length, sample_times_s, observer, out);

  double burn_start = on ? 0.0 : -1.0;
  double tau_arc_start = 0.0;  // start of the current arc (a switch, or 0)
  state_type ys{};
  // A well-posed propagation takes a few hundred steps; a runaway iterate (huge
  // costates, chattering switches) is stopped early as an evaluation failure.
  const int max_steps = 200000;
  int steps_left = max_steps;
  bool finished = false;
  const availability_view& nu = *m_availability;
  while (!finished) {
    std::pair<double, double> span;
    const double edge = limit_to_edge(stepper, nu, sm);
    if (!bounded_step(stepper, sys, steps_left, span, out.error)) return out;
    const double t0 = span.first;
    const double t1 = std::min(span.second, tau_f);
    auto state_at = [&](double tau, state_type& s) { stepper.calc_state(tau, s); };
    auto switching_at = [&](double tau, double primer_norm) {
      stepper.calc_state(tau, ys);
      return switching_value{primer_norm / ys[idx_mass] - ys[idx_lambda_m], ys[idx_mass]};
    };
    const double root = locate_switch(sm, t0, t1, tau_arc_start, on, switching_at);
    if (std::isnan(root)) {
      out.error = non_finite_switching;
      return out;
    }

    if (root >= 0) {
      state_type yr;
      stepper.calc_state(root, yr);
      samples.emit(root, false, on, state_at);
      if constexpr (with_jacobian) jump_sensitivities(sm, root, on, yr);
      if (!record_switch(root / n, on, burn_start, out)) return out;
      tau_arc_start = root;
      stepper.initialize(yr, root, std::max(stepper.current_time_step(), 1e-6));
      continue;
    }

    samples.emit(t1, true, on, state_at);
    if (span.second >= tau_f) {
      stepper.calc_state(tau_f, ys);
      finished = true;
    }
    settle_on_edge(stepper, edge);
  }
  if (on) out.burn_time_s += m_problem.duration_s - burn_start;
  if (nu.active())
    out.burn_time_s = nu.clipped_burn_time(out.thrust_on_at_start, out.switch_times_s, m_problem.duration_s);

  fill_terminal(ys, m_problem, length, out);
  return out;
}

shooting_evaluation shooting_problem::evaluate_smoothed(const vecx& unknowns, double width, bool with_jacobian) const {
  return with_jacobian ? evaluate_smoothed_impl<true>(unknowns, width) : evaluate_smoothed_impl<false>(unknowns, width);
}

template <bool with_jacobian>
shooting_evaluation shooting_problem::evaluate_smoothed_impl(const vecx& unknowns, double width) const {
  using state_type = state_of<with_jacobian>;
  shooting_evaluation out;
  const int nd = m_problem.dimension;
  if (!finite_unknowns(unknowns, nd, out.error)) return out;
  if (!(width > 0)) throw std::invalid_argument("shooting: smoothing width must be > 0");
  scaled_model sm{{m_model.get(), m_model->mean_motion(), vec6::Zero()}, m_thrust_scale, m_mass_rate_scale};
  sm.w.head(nd) = unknowns.head(nd);
  sm.availability = m_availability->nu;  // nu evaluated where the steps are (no edges kept)
  state_type y = initial_state<state_type>(m_problem, m_length_scale_m, unknowns(nd));
  // No events: the step control resolves the throttle's transitions (of duration about
  // width / |dcS/dtau|) by itself, under the same maximum step as the exact propagation.
  auto stepper = odeint::make_dense_output(m_settings.abs_tol, m_settings.rel_tol, m_settings.max_step_rad,
                                           odeint::runge_kutta_dopri5<state_type>());
  const smoothed_functor<with_jacobian> sys{&sm, width};
  stepper.initialize(y, 0.0, std::min(0.01, m_tau_final));
  // A budget of 30000 steps: below width ~1e-7 the step count grows about as 1/width
  // (47000 at 1.8e-9 on the flattest shipped point), and a level that needs more is
  // one the rescue does better to skip than to pay for (measured: one random 4.5-rev
  // 3D case spent 20 s in such levels and failed anyway).
  const int max_steps = 30000;
  int steps_left = max_steps;
  const bool stepped = step_past(stepper, sys, m_tau_final, steps_left, out.error);
  out.integration_steps = max_steps - std::max(steps_left, 0);
  if (!stepped) return out;
  state_type ys;
  stepper.calc_state(m_tau_final, ys);
  fill_terminal(ys, m_problem, m_length_scale_m, out);
  return out;
}

structured_evaluation shooting_problem::evaluate_structured_integrated(const vecx& unknowns, bool on_at_start,
                                                                       const std::vector<double>& switch_times_s,
                                                                       bool with_jacobian) const {
  return with_jacobian ? integrated_structured_impl<true>(unknowns, on_at_start, switch_times_s)
                       : integrated_structured_impl<false>(unknowns, on_at_start, switch_times_s);
}

template <bool with_jacobian>
structured_evaluation shooting_problem::integrated_structured_impl(const vecx& unknowns, bool on_at_start,
                                                                   const std::vector<double>& switch_times_s) const {
  using state_type = state_of<with_jacobian>;
  structured_evaluation out;
  shooting_evaluation& term = out.terminal;
  const int nd = m_problem.dimension;
  if (!start_structured(unknowns, nd, m_problem.duration_s, on_at_start, switch_times_s, with_jacobian, out))
    return out;
  const double n = m_model->mean_motion();
  scaled_model sm{{m_model.get(), n, vec6::Zero()}, m_thrust_scale, m_mass_rate_scale};
  sm.w.head(nd) = unknowns.head(nd);
  state_type y = initial_state<state_type>(m_problem, m_length_scale_m, unknowns(nd));
  bool on = on_at_start;
  system_functor<with_jacobian> sys{&sm, &on};
  auto stepper = odeint::make_dense_output(m_settings.abs_tol, m_settings.rel_tol, m_settings.max_step_rad,
                                           odeint::runge_kutta_dopri5<state_type>());
  const std::size_t k = switch_times_s.size();
  double tau = 0, burn_start = 0;
  int steps_left = 200000;
  for (std::size_t arc = 0; arc <= k; ++arc) {
    const double tau_end = arc < k ? n * switch_times_s[arc] : m_tau_final;
    stepper.initialize(y, tau, std::min(0.01, tau_end - tau));
    if (!step_past(stepper, sys, tau_end, steps_left, term.error, *m_availability, sm)) return out;
    stepper.calc_state(tau_end, y);
    tau = tau_end;
    if (arc == k) break;
    // c S and its derivatives at the switch, as in the jump of evaluate().
    const double scaled_mass = y[idx_mass];
    const vec3 q = sm.primer(tau);
    const double primer_norm = q.norm();
    out.switching.push_back(primer_norm / scaled_mass - y[idx_lambda_m]);
    out.switching_rate.push_back(n * sm.switching_rate(tau, scaled_mass));
    if constexpr (with_jacobian) {
      mat63 scaled_control;
      mat36 scaled_primer_map;
      sm.matrices(tau, scaled_control, scaled_primer_map);
      const vec3 unit_primer = primer_norm > 0 ? vec3(q / primer_norm) : vec3::Zero();
      const row7 ds = sm.switching_gradient(const_sens_map(y.data() + base_size), scaled_primer_map, unit_primer,
                                            primer_norm, scaled_mass);
      for (int c = 0; c <= nd; ++c) out.switching_jacobian(static_cast<Eigen::Index>(arc), c) = ds(c < nd ? c : 6);
    }
    toggle_thrust(switch_times_s[arc], on, burn_start, term.burn_time_s);
  }
  if (on) term.burn_time_s += m_problem.duration_s - burn_start;
  if (m_availability->active())
    term.burn_time_s = m_availability->clipped_burn_time(on_at_start, switch_times_s, m_problem.duration_s);
  term.switch_times_s = switch_times_s;
  fill_terminal(y, m_problem, m_length_scale_m, term);
  return out;
}

matx shooting_problem::finite_difference_jacobian(const vecx& unknowns, double relative_step) const {
  const int k = unknown_count();
  matx jac(k, k);
  for (int c = 0; c < k; ++c) {
    const double h = relative_step * std::max(std::abs(unknowns(c)), 1e-3);
    vecx up = unknowns, um = unknowns;
    up(c) += h;
    um(c) -= h;
    const auto ep = evaluate(up, false), em = evaluate(um, false);
    if (!ep.ok || !em.ok) return matx::Constant(k, k, NAN);
    jac.col(c) = (ep.residual - em.residual) / (2 * h);
  }
  return jac;
}

}  // namespace roeopt
