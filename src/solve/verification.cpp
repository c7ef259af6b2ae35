#include "solve/verification.hpp"
#include "solve/solve_steps.hpp"

#include <algorithm>
#include <array>
#include <boost/numeric/odeint.hpp>
#include <cmath>

#include "core/constants.hpp"
#include "ocp/shooting_detail.hpp"
#include "solve/fixed_steering.hpp"

namespace roeopt {

namespace {

namespace odeint = boost::numeric::odeint;

// The verification's own flight of an answer: from lambda(0) and lambda_m(0) alone, with
// nothing of the solve but the planner model's A (Phi = exp(A t)) and B. The costates
// lambda (dlambda/dt = -A^T lambda), the ROE, the mass and lambda_m (model.md sec. 4)
// are integrated together by Odeint (Dormand-Prince, dense output, 1e-12 on the scaled
// state), the thrust along p = B(t)^T lambda(t) of the integrated costates, and the
// switches are its own: the sign changes of S = |p|/m - lambda_m/c, scanned on the
// dense output and refined by bisection (not the shooting's search, not TOMS 748).
//
// The scan's spacing. S is evaluated at pieces of 1/256 revolution. A piece whose ends
// have S of the arc's sign holds no switch when |S(a)| + |S(b)| > h sup|dS/dt| (S would
// travel to zero and back), with |dS/dt| = |p . dp/dt| / (|p| m) bounded by sup|dp/dt| /
// min m, and near an extremum of |p| by sup|p . p'| / (min|p| min m): with M2 the model's
// proven curvature bound (planner_model::primer_accel_bound, taken once over the whole
// step, so a bound on each piece of it), sup|p'| <= P1 = (|p'(a)| +
// |p'(b)| + h M2) / 2, sup|p| <= (|p(a)| + |p(b)| + h P1) / 2, min|p| >= (|p(a)| + |p(b)| -
// h P1) / 2 and |d(p . p')/dt| <= P1^2 + sup|p| M2; times a margin of 2 for the dense
// output's own S. Else the piece is cut in 8, down to 2^-22 revolution (~1.5 ms in LEO),
// where S's sign at the piece's ends decides: an arc longer than that always has a
// scanned point inside, so none is missed. (The shooting's search resolves arcs down
// to min_detectable_burn_s, 1/8192 revolution, and finds shorter ones at the extrema of
// |p|; the flight's finer scan sees those too.)
struct independent_flight {
  bool ok = false;
  std::string error;
  bool thrust_on_at_start = false;
  std::vector<double> switch_times_s;
  vec6 roe_final_m = vec6::Constant(NAN);
  double lambda_m_final = NAN;
  // lambda / |lambda0| at the requested times, of the integrated costates: the primer
  // there is |lambda0| B^T of it (primer_at), formed only where a check takes it.
  std::vector<vec6> unit_costates;
  double lambda_scale = NAN;
  vec3 primer_at(const planner_model& model, double t_s, std::size_t sample) const {
    return lambda_scale * (model.control_matrix(t_s).transpose() * unit_costates[sample]);
  }
  // What S's rounding allows X(tf) to move by [m, per component]: at each switch, S is
  // known to 1e-14 of |p|/m, so the switch to dt = that / |dS/dt|, and X(tf) to
  // |Phi(tf, t_s) B(t_s) (T/m) p^| dt (the thrust's jump there), summed over switches.
  // At rounding level but where S is flat (near the free drift, where a switch is
  // resolved to ~1e-6 s and the drift carries it over the revolutions).
  vec6 terminal_allowance_m = vec6::Zero();
};

class independent_flyer {
 public:
  using state = std::array<double, 14>;  // X / L (6), m / m0, lambda_m / lambda_m0, lambda / |lambda0| (6)

  independent_flyer(const transfer_problem& problem, const planner_model& model, const vec6& lambda0, double lambda_m0)
      : m_problem(problem), m_model(model), m_lambda_m0(lambda_m0) {
    m_lambda0 = lambda0;
    if (problem.planar()) m_lambda0.tail<2>().setZero();
    m_lambda_scale = m_lambda0.norm();
    m_length = std::max({problem.roe_initial_m.cwiseAbs().maxCoeff(), problem.roe_final_m.cwiseAbs().maxCoeff(), 1.0});
    m_unit_costates = m_lambda_scale > 0 ? vec6(m_lambda0 / m_lambda_scale) : vec6::Zero();
    m_primer_scale = problem.exhaust_velocity_mps * m_lambda_scale / (lambda_m0 * problem.mass_kg);
    if (!model.state_matrix_varies()) {
      const mat6 a = model.state_matrix_at(0.0);
      for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j)
          if (a(i, j) != 0) m_plant_entries.push_back({i, j, a(i, j)});
    }
  }

  independent_flight fly(const std::vector<double>& times_s, const burn_structure* prescribed) const {
    independent_flight out;
    if (!(m_lambda_scale > 0 && std::isfinite(m_lambda_scale) && std::isfinite(m_lambda_m0) && m_lambda_m0 != 0)) {
      out.error = "costates zero or not finite";
      return out;
    }
    const double n = m_model.mean_motion(), tf = m_problem.duration_s;
    const double revolution_s = constants::two_pi / n;
    state y{};
    for (int i = 0; i < 6; ++i) {
      y[static_cast<std::size_t>(i)] = m_problem.roe_initial_m(i) / m_length;
      y[static_cast<std::size_t>(8 + i)] = m_unit_costates(i);
    }
    y[6] = 1;
    y[7] = 1;
    bool on = prescribed ? prescribed->on_at_start : switching(0.0, y).s > 0;
    out.thrust_on_at_start = on;
    std::size_t next_prescribed = 0;
    std::size_t nu_piece = 0;  // the piece of nu the right-hand side last used (its lookup's hint)
    const auto rhs = [&](const state& x, state& dx, double t) { derivative(x, dx, t, on, nu_piece); };
    auto stepper = odeint::make_dense_output(1e-12, 1e-12, revolution_s / 64, odeint::runge_kutta_dopri5<state>());
    stepper.initialize(y, 0.0, std::min(1.0, tf));
    std::size_t next_sample = 0;
    double arc_start = 0;
    constexpr int max_steps = 1000000;
    constexpr std::size_t max_switches = 10000;
    state ys;
    out.unit_costates.reserve(times_s.size());
    out.lambda_scale = m_lambda_scale;
    const auto take_samples = [&](double until, bool inclusive) {
      for (; next_sample < times_s.size() &&
             (times_s[next_sample] < until || (inclusive && times_s[next_sample] <= until));
           ++next_sample) {
        stepper.calc_state(std::min(times_s[next_sample], stepper.current_time()), ys);
        out.unit_costates.push_back(costates(ys));
      }
    };
    // nu(t)'s edges (where the available thrust jumps or a penumbra starts or ends): no
    // step with the thrust on crosses one, so that each step integrates a smooth
    // right-hand side. With the thrust off nu is not in the right-hand side (derivative),
    // which is then the same smooth function on both sides of an edge: a coast's step
    // crosses edges, and a switch on inside it restarts the stepper at the switch, before
    // the first edge the burn meets.
    const std::vector<double> edges =
        m_problem.thrust_restricted() ? m_problem.availability->edges_s() : std::vector<double>{};
    std::size_t next_edge = 0;
    // S at the end of the last step, which the next one starts from (the dense output
    // there is the step's end state, at theta = 1 and theta = 0 alike); none after a
    // switch, where the stepper restarts.
    point step_end{NAN, NAN, NAN, NAN, NAN, NAN};
    for (int step = 0;; ++step) {
      if (step > max_steps) {
        out.error = "more than 1e6 steps";
        return out;
      }
      const double now = stepper.current_time();
      while (next_edge < edges.size() && edges[next_edge] <= now + 1e-9 * revolution_s) ++next_edge;
      if (on && next_edge < edges.size() && now + stepper.current_time_step() > edges[next_edge]) {
        const state here = stepper.current_state();
        stepper.initialize(here, now, edges[next_edge] - now);
      }
      const auto span = stepper.do_step(rhs);
      const double ta = span.first, tb = std::min(span.second, tf);
      double root = -1;
      if (prescribed) {
        if (next_prescribed < prescribed->switch_times_s.size() && prescribed->switch_times_s[next_prescribed] <= tb)
          root = prescribed->switch_times_s[next_prescribed++];
      } else {
        root = first_switch(stepper, ta, tb, arc_start, on, step_end);
        if (std::isnan(root)) {
          out.error = "non-finite switching function";
          return out;
        }
      }
      if (root >= 0) {
        take_samples(root, true);
        state yr;
        stepper.calc_state(root, yr);
        if (!prescribed) add_switch_allowance(root, yr, out.terminal_allowance_m);
        on = !on;
        out.switch_times_s.push_back(root);
        if (out.switch_times_s.size() > max_switches) {
          out.error = "more than 10000 switches";
          return out;
        }
        arc_start = root;
        stepper.initialize(yr, root, std::max(std::min(stepper.current_time_step(), revolution_s / 64), 1e-6));
        continue;
      }
      if (span.second >= tf) {
        take_samples(tf, true);
        stepper.calc_state(tf, ys);
        for (int i = 0; i < 6; ++i) out.roe_final_m(i) = ys[static_cast<std::size_t>(i)] * m_length;
        out.lambda_m_final = ys[7] * m_lambda_m0;
        out.ok = std::all_of(ys.begin(), ys.end(), [](double v) { return std::isfinite(v); });
        if (!out.ok) out.error = "non-finite state";
        return out;
      }
      take_samples(tb, false);
    }
  }

 private:
  double available(double t) const { return m_problem.thrust_restricted() ? m_problem.availability->at(t) : 1.0; }
  double available(double t, std::size_t& piece) const {
    return m_problem.thrust_restricted() ? m_problem.availability->at(t, piece) : 1.0;
  }
  static vec6 costates(const state& x) {
    vec6 l;
    for (int i = 0; i < 6; ++i) l(i) = x[static_cast<std::size_t>(8 + i)];
    return l;
  }
  // A(t) x and A(t)^T l: where A is constant, over its nonzero entries only (the
  // Keplerian plant has one): the dense products' sums less their zero terms. A varying A
  // is formed once for both.
  void plant_products(double t, const vec6& x, const vec6& l, vec6& ax, vec6& atl) const {
    if (m_model.state_matrix_varies()) {
      const mat6 a = m_model.state_matrix_at(t);
      ax = a * x;
      atl = a.transpose() * l;
      return;
    }
    ax.setZero();
    for (const auto& e : m_plant_entries) ax(e.row) += e.value * x(e.col);
    atl = constant_plant_transpose_times(l);
  }
  // A(t)^T l alone (the primer's rate in the switching function), without A x.
  vec6 plant_transpose_times(double t, const vec6& l) const {
    if (m_model.state_matrix_varies()) return m_model.state_matrix_at(t).transpose() * l;
    return constant_plant_transpose_times(l);
  }
  vec6 constant_plant_transpose_times(const vec6& l) const {
    vec6 atl = vec6::Zero();
    for (const auto& e : m_plant_entries) atl(e.col) += e.value * l(e.row);
    return atl;
  }
  void derivative(const state& x, state& dx, double t, bool on, std::size_t& nu_piece) const {
    vec6 roe, l = costates(x);
    for (int i = 0; i < 6; ++i) roe(i) = x[static_cast<std::size_t>(i)];
    vec6 roe_rate, a_transpose_l;
    plant_products(t, roe, l, roe_rate, a_transpose_l);
    const vec6 l_rate = -a_transpose_l;
    double mass_rate = 0, lambda_m_rate = 0;
    // The thrust available, nu(t) T (the Earth's shadow: 0 in umbra, the lit fraction in
    // penumbra); nu's edges end the flight's steps with the thrust on (fly), so it is
    // smooth within one. None in the umbra: the coast's right-hand side.
    const double thrust = on ? available(t, nu_piece) * m_problem.thrust_N : 0.0;
    if (thrust > 0) {
      const mat63 b = m_model.control_matrix(t);
      const vec3 p = b.transpose() * l;
      const double pn = p.norm();
      const double accel = thrust / (m_problem.mass_kg * x[6]);  // nu T / m
      if (pn > 0) roe_rate += (accel / m_length) * (b * (p / pn));
      mass_rate = -thrust / (m_problem.exhaust_velocity_mps * m_problem.mass_kg);
      // dlambda_m/dt = nu T |p| / m^2, p = |lambda0| p~
      lambda_m_rate =
          thrust * m_lambda_scale * pn / (m_problem.mass_kg * m_problem.mass_kg * x[6] * x[6] * m_lambda_m0);
    }
    for (int i = 0; i < 6; ++i) {
      dx[static_cast<std::size_t>(i)] = roe_rate(i);
      dx[static_cast<std::size_t>(8 + i)] = l_rate(i);
    }
    dx[6] = mass_rate;
    dx[7] = lambda_m_rate;
  }
  void add_switch_allowance(double t, const state& x, vec6& allowance) const {
    mat63 b, b_rate;
    m_model.control_matrices(t, b, &b_rate, nullptr);
    const vec6 l = costates(x);
    const vec3 p = b.transpose() * l;
    const vec3 p_rate = b_rate.transpose() * l - b.transpose() * plant_transpose_times(t, l);
    const double pn = p.norm();
    if (!(pn > 0)) return;
    const double s_rate = m_primer_scale * std::abs(p.dot(p_rate)) / (pn * x[6]);  // |dS~/dt|
    const double s_rounding = 1e-14 * m_primer_scale * pn / x[6];
    // At most 1e-5 s, the coarsest switch resolution measured near the free drift
    // (check_crossings): a flatter crossing is given no more.
    const double dt = s_rate > 0 ? std::min(s_rounding / s_rate, 1e-5) : 1e-5;
    const double accel = available(t) * m_problem.thrust_N / (m_problem.mass_kg * x[6]);
    const vec6 jump = m_model.transition(m_problem.duration_s, t) * (b * (p / pn)) * (accel * dt);
    allowance += jump.cwiseAbs();
  }
  struct point {
    double t, s, mass, rate, norm, growth;  // S / (lambda_m0 / c), m / m0, |dp~/dt|, |p~|, p~ . dp~/dt
  };
  // S scaled by c / lambda_m0: (c |lambda0| / (lambda_m0 m0)) |p~| / m~ - lambda_m / lambda_m0.
  point switching(double t, const state& x) const {
    mat63 b, b_rate;
    m_model.control_matrices(t, b, &b_rate, nullptr);
    const vec6 l = costates(x);
    const vec3 p = b.transpose() * l;
    const vec3 p_rate = b_rate.transpose() * l - b.transpose() * plant_transpose_times(t, l);
    return {t, m_primer_scale * p.norm() / x[6] - x[7], x[6], p_rate.norm(), p.norm(), p.dot(p_rate)};
  }
  template <class Stepper>
  point at(Stepper& stepper, double t) const {
    state x;
    stepper.calc_state(t, x);
    return switching(t, x);
  }
  static bool consistent(double s, bool on) { return on ? s > 0 : s < 0; }
  // The first switch in the step [ta, tb], or -1. `step_end`: S at the previous step's
  // end, taken for S at ta when it is there; set to S at tb when no switch is found.
  template <class Stepper>
  double first_switch(Stepper& stepper, double ta, double tb, double arc_start, bool on, point& step_end) const {
    const double piece = constants::two_pi / m_model.mean_motion() / 256;
    const int pieces = std::max(1, static_cast<int>(std::ceil((tb - ta) / piece)));
    point a = step_end.t == ta ? step_end : at(stepper, ta);
    step_end.t = NAN;
    if (ta == arc_start) a.s = 0;
    const double accel = m_model.primer_accel_bound(m_unit_costates, ta, tb);
    for (int k = 1; k <= pieces; ++k) {
      const point b = at(stepper, k == pieces ? tb : ta + (tb - ta) * k / pieces);
      if (!(std::isfinite(a.s) && std::isfinite(b.s))) return NAN;
      const double r = scan(stepper, a, b, on, accel);
      if (r != -1) return r;
      a = b;
    }
    step_end = a;
    return -1;
  }
  // `accel`: the model's bound on |p''| over an interval holding [a, b].
  template <class Stepper>
  double scan(Stepper& stepper, const point& a, const point& b, bool on, double accel) const {
    const double h = b.t - a.t;
    if ((a.s == 0 || consistent(a.s, on)) && consistent(b.s, on)) {
      const double speed = 0.5 * (a.rate + b.rate + h * accel);
      double slope = speed;
      const double norm_min = 0.5 * (a.norm + b.norm - h * speed);
      if (norm_min > 0) {
        const double norm_max = 0.5 * (a.norm + b.norm + h * speed);
        const double growth_max =
            0.5 * (std::abs(a.growth) + std::abs(b.growth) + h * (speed * speed + norm_max * accel));
        slope = std::min(slope, growth_max / norm_min);
      }
      if (std::abs(a.s) + std::abs(b.s) > h * 2 * m_primer_scale * slope / std::min(a.mass, b.mass)) return -1;
    }
    const double resolution_s = constants::two_pi / m_model.mean_motion() / (1 << 22);
    // A switch needs S of the wrong sign beyond its rounding (1e-14 of |p|/m, the first of
    // the two terms of S): a tangency within rounding of zero is not one.
    if (h <= resolution_s)
      return -b.s * (on ? 1 : -1) > 1e-14 * m_primer_scale * b.norm / b.mass ? bisect(stepper, a, b, on) : -1;
    constexpr int cuts = 8;
    point lo = a;
    for (int k = 1; k <= cuts; ++k) {
      const point hi = k == cuts ? b : at(stepper, a.t + h * k / cuts);
      if (!std::isfinite(hi.s)) return NAN;
      const double r = scan(stepper, lo, hi, on, accel);
      if (r != -1) return r;
      lo = hi;
    }
    return -1;
  }
  // The switch between a (S of the arc's sign, or zero at its start) and b (not): by
  // bisection to 1e-12 of the time, or 80 halvings.
  template <class Stepper>
  double bisect(Stepper& stepper, point a, point b, bool on) const {
    for (int i = 0; i < 80 && b.t - a.t > 1e-12 * std::max(1.0, b.t); ++i) {
      const point m = at(stepper, 0.5 * (a.t + b.t));
      if (!std::isfinite(m.s)) return NAN;
      (consistent(m.s, on) ? a : b) = m;
    }
    return 0.5 * (a.t + b.t);
  }

  const transfer_problem& m_problem;
  const planner_model& m_model;
  struct plant_entry {
    int row, col;
    double value;
  };
  std::vector<plant_entry> m_plant_entries;  // A's nonzero entries where it is constant
  vec6 m_lambda0, m_unit_costates;
  double m_lambda_m0, m_lambda_scale, m_length, m_primer_scale;
};

// A uniform grid over [0, tf] with `per_rev` points per revolution, the switches, and
// at least 20 samples inside every arc: a fixed grid alone (1000 a revolution is one
// sample every 6 s at 750 km) would not see inside a 0.1-s burn.
std::vector<double> verification_times(const transfer_problem& problem, int per_rev,
                                       const std::vector<double>& switches) {
  const int count = std::max(16, static_cast<int>(std::ceil(per_rev * problem.revolutions())));
  std::vector<double> t(count + 1);
  for (int i = 0; i <= count; ++i) t[i] = problem.duration_s * i / count;
  t.insert(t.end(), switches.begin(), switches.end());
  constexpr int per_arc = 20;
  double start = 0;
  for (std::size_t k = 0; k <= switches.size(); ++k) {
    const double end = k < switches.size() ? switches[k] : problem.duration_s;
    for (int j = 1; j < per_arc; ++j) t.push_back(start + (end - start) * j / per_arc);
    start = end;
  }
  std::sort(t.begin(), t.end());
  return t;
}

// Thrust unit vector from alpha, beta (eq. 104) against the primer p = B(t)^T lambda(t)
// composed from the model's B and Phi, lambda(t) = Phi(0, t)^T lambda(0) (model.md
// sec. 4), not from the fused primer map the propagation uses: an independent check of
// the conventions used in the outputs.
double primer_angle(const planner_model& model, const vec6& lambda, double t_s, double alpha, double beta) {
  const vec3 p = model.control_matrix(t_s).transpose() * (model.transition(0.0, t_s).transpose() * lambda);
  const vec3 u{std::cos(beta) * std::sin(alpha), std::cos(beta) * std::cos(alpha), std::sin(beta)};
  const double pn = p.norm();
  if (pn == 0) return constants::pi;
  return std::atan2(u.cross(p).norm(), u.dot(p));  // accurate at small angles, unlike acos
}

}  // namespace

// Thrust angles (alpha from t towards r, beta out of plane; eqs. 122-123) of a primer.
void thrust_angles(const vec3& p, double& alpha, double& beta) {
  const double pn = p.norm();
  alpha = std::atan2(p(0), p(1));  // from t towards r (eqs. 122-123)
  beta = pn > 0 ? std::asin(std::clamp(p(2) / pn, -1.0, 1.0)) : 0.0;
}

// At each reported switch (the samples `at_switches`, in order): S = 0 to within 1e-6 s
// of time (or S's resolution, below), and S crossing in the direction of the arc change
// (on -> off needs dS/dt < 0). Clears `switch_list_ok` where the propagation's own
// switch (`own_switches`) is elsewhere; sets v's switch residuals.
bool check_crossings(const shooting_problem& shooting, const shooting_costates& costates,
                     const std::vector<propagated_sample>& at_switches, bool thrust_on_at_start,
                     const std::vector<double>& own_switches, bool& switch_list_ok, verification_report& v) {
  const planner_model& model = shooting.model();
  const double c = shooting.problem().exhaust_velocity_mps;
  bool crossings_ok = true;
  bool on = thrust_on_at_start;
  for (const auto& s : at_switches) {
    const double ts = s.t_s;
    mat36 map, rate;
    model.primer_maps(ts, map, rate);
    const vec3 p = map * costates.lambda0;
    const vec3 pdot = rate * costates.lambda0;
    const double sdot = p.dot(pdot) / (p.norm() * s.mass_kg);
    const double s_value = shooting.switching_function(costates, ts, s.mass_kg, s.lambda_m);
    const double residual_s = std::abs(s_value / sdot);
    v.max_switch_residual_s = std::max(v.max_switch_residual_s, residual_s);
    // S = |p|/m - lambda_m/c is a difference of two terms of ~lambda_m/c, which two
    // propagations of one solution (with and without the variational equations, so with
    // different steps) give to ~1e-15 of that, so a switch is located no better than
    // 1e-14 (lambda_m/c) / |dS/dt|. That exceeds 1e-6 s only where S is nearly flat:
    // near the free drift at high thrust (|dS/dt| ~ 1e-13 per s, the limit 1e-5 s; the
    // residual measured there is 1.3e-6 s).
    const double limit_s = std::max(1e-6, 1e-14 * (s.lambda_m / c) / std::abs(sdot));
    v.switch_residual_limit_s = std::max(v.switch_residual_limit_s, limit_s);
    if (!(residual_s <= limit_s)) crossings_ok = false;
    const std::size_t k = static_cast<std::size_t>(&s - at_switches.data());
    if (switch_list_ok && k < own_switches.size() && !(std::abs(own_switches[k] - ts) <= limit_s))
      switch_list_ok = false;
    if ((on && sdot >= 0) || (!on && sdot <= 0)) crossings_ok = false;
    on = !on;
  }
  return crossings_ok;
}

// With `prescribed` (a singular transfer) the propagation follows that schedule, and
// instead of the sign of S on each arc and its crossings, S = 0 throughout is checked:
// |S| <= 1e-8 of the switching scale (the singular test allows 1e-9 of flatness in the
// primer; S's rounding is ~1e-15).
void verify(const transfer_problem& problem, const solver_options& options, const shooting_problem& shooting,
            const shooting_costates& costates, solve_result& r, const burn_structure* prescribed) {
  auto& v = r.checks;
  v.switching_scale = costates.lambda_m0 / problem.exhaust_velocity_mps;
  v.min_switching_on_burn = INFINITY;
  v.max_switching_on_coast = -INFINITY;
  v.max_primer_angle_rad = 0;
  v.max_switch_residual_s = 0;
  v.switch_residual_limit_s = 1e-6;
  const planner_model& model = shooting.model();
  // Samples within this distance of a switch have |S| at rounding level; their sign is
  // checked at the arc ends instead (the crossing direction below).
  const double guard_s = 1e-3;
  std::vector<propagated_sample> at_switches;
  const double c = problem.exhaust_velocity_mps;
  bool thrust_in_the_dark = false;  // a sample with thrust where nu = 0 (fails switching_ok)
  auto observe = [&](const propagated_sample& s) {
    const vec3& p = s.primer;  // eq. 124: S = |p|/m - lambda_m/c
    const double sw = (p.norm() / s.mass_kg - s.lambda_m / c) / v.switching_scale;
    double nearest = INFINITY;
    for (double ts : r.switch_times_s) nearest = std::min(nearest, std::abs(s.t_s - ts));
    // (A prescribed schedule has no crossings to check: S is zero on both sides.)
    if (!prescribed && nearest == 0) at_switches.push_back(s);
    if (prescribed) {
      // Both extremes of S, whatever the thrust: on a singular arc they must both vanish.
      v.min_switching_on_burn = std::min(v.min_switching_on_burn, sw);
      v.max_switching_on_coast = std::max(v.max_switching_on_coast, sw);
    } else if (s.availability == 0) {
      // No thrust available (the umbra): S may take either sign, and no thrust may fall.
      if (s.thrust_on) thrust_in_the_dark = true;
    } else if (nearest > guard_s) {
      if (s.thrust_on)
        v.min_switching_on_burn = std::min(v.min_switching_on_burn, sw);
      else
        v.max_switching_on_coast = std::max(v.max_switching_on_coast, sw);
    }
    if (s.thrust_on) {
      // The direction the propagation integrated, as (alpha, beta) (eqs. 122-123),
      // against the primer composed from the model's B and Phi.
      double alpha, beta;
      thrust_angles(s.thrust_direction, alpha, beta);
      v.max_primer_angle_rad =
          std::max(v.max_primer_angle_rad, primer_angle(model, costates.lambda0, s.t_s, alpha, beta));
    }
  };
  const std::vector<double> times = verification_times(problem, options.verification_grid_per_rev, r.switch_times_s);
  // The verification's own flight (independent_flyer), and the solve's thrust direction
  // at each sample against its primer.
  const independent_flight flight =
      independent_flyer(problem, model, costates.lambda0, costates.lambda_m0).fly(times, prescribed);
  v.independent_primer_angle_rad = 0;
  std::size_t sample_index = 0;
  const auto observe_both = [&](const propagated_sample& s) {
    observe(s);
    if (s.thrust_on && flight.ok && sample_index < flight.unit_costates.size()) {
      const vec3 p = flight.primer_at(model, times[sample_index], sample_index);
      const vec3& u = s.thrust_direction;
      const double angle = p.norm() > 0 ? std::atan2(u.cross(p).norm(), u.dot(p)) : constants::pi;
      v.independent_primer_angle_rad = std::max(v.independent_primer_angle_rad, angle);
    }
    ++sample_index;
  };
  const auto ev = shooting.evaluate(shooting.unknowns_from_costates(costates), false, times, observe_both, prescribed);
  if (flight.ok) {
    v.independent_terminal_error_m =
        (flight.roe_final_m - problem.roe_final_m).head(problem.dimension).lpNorm<Eigen::Infinity>();
    v.independent_terminal_allowance_m = flight.terminal_allowance_m.head(problem.dimension).maxCoeff();
    v.independent_mass_costate_error = std::abs(flight.lambda_m_final - 1.0);
    v.independent_switch_count = static_cast<int>(flight.switch_times_s.size());
  } else {
    v.independent_terminal_error_m = v.independent_mass_costate_error = v.independent_primer_angle_rad = NAN;
    v.independent_terminal_allowance_m = NAN;
    v.independent_switch_count = -1;
  }
  if (!ev.ok || !flight.ok) {
    // Nothing of an answer whose own verification does not propagate is verified.
    v.terminal_error_m = v.mass_costate_error = NAN;
    v.terminal_ok = v.mass_costate_ok = v.switching_ok = v.primer_ok = v.gap_ok = false;
    return;
  }
  // The terminal error and lambda_m(tf) of this propagation's own final state.
  v.terminal_error_m = (ev.roe_final_m - problem.roe_final_m).head(problem.dimension).lpNorm<Eigen::Infinity>();
  v.mass_costate_error = std::abs(ev.lambda_m_final - 1.0);
  // Its own switch list must be the reported one: the same count, the same thrust at the
  // start, and times within the switch tolerance (below; a missed or extra burn fails).
  bool switch_list_ok =
      ev.switch_times_s.size() == r.switch_times_s.size() && ev.thrust_on_at_start == r.thrust_on_at_start;
  // At each switch: S = 0 and the crossing's direction (check_crossings).
  const bool each_crossing_ok =
      check_crossings(shooting, costates, at_switches, r.thrust_on_at_start, ev.switch_times_s, switch_list_ok, v);
  const bool crossings_ok = at_switches.size() == r.switch_times_s.size() && each_crossing_ok;
  // The flight's own switches against the reported ones: the same count, the same thrust
  // at the start, each within twice the switch tolerance of check_crossings (the
  // flight's switches are located to ~1e-9 s where S is steep: 1e-12 of S over |dS/dt|
  // ~ n).
  v.independent_switch_shift_s = NAN;
  bool independent_switches_ok =
      flight.switch_times_s.size() == r.switch_times_s.size() && flight.thrust_on_at_start == r.thrust_on_at_start;
  if (independent_switches_ok) {
    v.independent_switch_shift_s = 0;
    for (std::size_t k = 0; k < r.switch_times_s.size(); ++k)
      v.independent_switch_shift_s =
          std::max(v.independent_switch_shift_s, std::abs(flight.switch_times_s[k] - r.switch_times_s[k]));
    // Each propagation puts a switch within the limit of S's root, so the two within
    // twice it (measured: 4.6e-6 s against a limit of 4.4e-6 s near the free drift).
    independent_switches_ok = v.independent_switch_shift_s <= 2 * v.switch_residual_limit_s;
  }
  if (v.min_switching_on_burn == INFINITY) v.min_switching_on_burn = NAN;
  if (v.max_switching_on_coast == -INFINITY) v.max_switching_on_coast = NAN;
  v.terminal_ok =
      v.terminal_error_m <= options.accept_terminal_error_m &&
      v.independent_terminal_error_m <= options.accept_terminal_error_m + v.independent_terminal_allowance_m;
  v.mass_costate_ok = v.mass_costate_error <= options.accept_mass_costate_error &&
                      v.independent_mass_costate_error <= options.accept_mass_costate_error;
  switch_list_ok = switch_list_ok && independent_switches_ok;
  if (prescribed) {
    constexpr double singular_switching_limit = 1e-8;
    v.switching_ok = switch_list_ok && std::abs(v.min_switching_on_burn) <= singular_switching_limit &&
                     std::abs(v.max_switching_on_coast) <= singular_switching_limit;
  } else {
    // S may sit within its rounding of zero on the wrong side of an arc (a tangency the
    // switch search does not take for a switch, shooting_detail::switch_rounding of
    // |p|/m; S / scale is ~|p|/m / (lambda_m/c) ~ 1 there, 2x for margin).
    constexpr double sign_floor = 2 * shooting_detail::switch_rounding;
    v.switching_ok = crossings_ok && switch_list_ok && !(v.min_switching_on_burn <= -sign_floor) &&
                     !(v.max_switching_on_coast >= sign_floor) && !thrust_in_the_dark;
  }
  v.primer_ok = v.max_primer_angle_rad <= options.accept_primer_angle_rad &&
                v.independent_primer_angle_rad <= options.accept_primer_angle_rad;
  v.gap_ok = r.optimality_gap <= options.accept_optimality_gap;
}

verification_report verify_solution(const transfer_problem& problem, const solver_options& options,
                                    const solve_result& result) {
  const shooting_problem shooting(problem, solve_steps::integration_from(options));
  solve_result checked = result;
  const burn_structure schedule{result.thrust_on_at_start, result.switch_times_s};
  verify(problem, options, shooting, {result.lambda0, result.lambda_m0}, checked,
         (result.singular_arc || result.schedule_prescribed) ? &schedule : nullptr);
  return checked.checks;
}

std::vector<propagated_sample> sample_plan(const transfer_problem& problem_in, const solver_options& options,
                                           const solve_result& result, const std::vector<double>& times_s) {
  const transfer_problem problem = as_planned(problem_in, result);  // the nu the plan was solved with
  if (const auto fixed = fixed_plan_of(result, problem.duration_s)) return sample_fixed_plan(problem, *fixed, times_s);
  const shooting_problem shooting(problem, solve_steps::integration_from(options));
  const bool costates_known = result.lambda0.allFinite() && std::isfinite(result.lambda_m0);
  if (!costates_known) {
    if (result.status != solve_status::converged || result.burn_arcs != 0) return {};
    std::vector<propagated_sample> out(times_s.size());
    for (std::size_t i = 0; i < times_s.size(); ++i) {
      out[i].t_s = times_s[i];
      out[i].roe_m = shooting.model().transition(times_s[i], 0.0) * problem.roe_initial_m;
      out[i].mass_kg = problem.mass_kg;
    }
    return out;
  }
  const shooting_costates costates{result.lambda0, result.lambda_m0};
  const burn_structure schedule{result.thrust_on_at_start, result.switch_times_s};
  auto ev = shooting.evaluate(shooting.unknowns_from_costates(costates), false, times_s, nullptr,
                              (result.singular_arc || result.schedule_prescribed) ? &schedule : nullptr);
  if (!ev.ok || ev.samples.size() != times_s.size()) return {};
  return std::move(ev.samples);
}

trajectory_samples sample_trajectory(const transfer_problem& problem_in, const solver_options& options,
                                     const solve_result& result, int samples) {
  trajectory_samples out;
  const std::optional<fixed_plan> fixed = fixed_plan_of(result, problem_in.duration_s);
  if (!fixed && (!result.lambda0.allFinite() || !std::isfinite(result.lambda_m0))) return out;
  const transfer_problem problem = as_planned(problem_in, result);  // the nu the plan was solved with
  std::vector<double> times(std::max(samples, 2));
  for (std::size_t i = 0; i < times.size(); ++i)
    times[i] = problem.duration_s * static_cast<double>(i) / static_cast<double>(times.size() - 1);
  // Each switch appears twice, so that a plot of the thrust flag has vertical edges.
  for (double ts : result.switch_times_s) times.insert(times.end(), {ts, ts});
  std::sort(times.begin(), times.end());
  // A fixed-steered plan: its own samples, its thrust angles on its burns (NaN on coasts,
  // and S: no costates steer it). Otherwise the shooting's, along the primer.
  const shooting_costates costates{result.lambda0, result.lambda_m0};
  std::optional<shooting_problem> shooting;
  std::shared_ptr<const planner_model> fixed_model;
  std::vector<propagated_sample> flown;
  if (fixed) {
    fixed_model = problem.planner();
    flown = sample_fixed_plan(problem, *fixed, times);
  } else {
    shooting.emplace(problem, solve_steps::integration_from(options));
    const burn_structure schedule{result.thrust_on_at_start, result.switch_times_s};
    auto ev = shooting->evaluate(shooting->unknowns_from_costates(costates), false, times, nullptr,
                                 (result.singular_arc || result.schedule_prescribed) ? &schedule : nullptr);
    flown = std::move(ev.samples);
  }
  const planner_model& model = fixed ? *fixed_model : shooting->model();
  for (std::size_t i = 0; i < flown.size(); ++i) {
    const auto& s = flown[i];
    bool on = s.thrust_on;
    if (i + 1 < flown.size() && flown[i + 1].t_s == s.t_s) on = !flown[i + 1].thrust_on;
    double alpha = NAN, beta = NAN, switching = NAN;
    if (fixed) {
      // The angles on a burn including its end (the sample before a switch off is on).
      if (const fixed_burn* b = fixed->burn_at(s.t_s); b && s.t_s >= b->start_s && s.t_s <= b->start_s + fixed->burn_s)
        alpha = b->alpha_rad, beta = b->beta_rad;
    } else {
      thrust_angles(model.primer_map(s.t_s) * costates.lambda0, alpha, beta);
      switching = shooting->switching_function(costates, s.t_s, s.mass_kg, s.lambda_m);
    }
    out.t_s.push_back(s.t_s);
    out.arg_latitude_rad.push_back(model.arg_latitude(s.t_s));
    out.mass_kg.push_back(s.mass_kg);
    out.alpha_rad.push_back(alpha);
    out.beta_rad.push_back(beta);
    out.switching.push_back(switching);
    out.thrust_on.push_back(on ? 1 : 0);
    out.roe_m.push_back(s.roe_m);
    out.hill_m.push_back(model.hill_position(s.roe_m, s.t_s));
  }
  return out;
}

}  // namespace roeopt
