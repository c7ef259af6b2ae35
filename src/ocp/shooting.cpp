#include "ocp/shooting.hpp"

#include <algorithm>
#include <array>
#include <boost/math/tools/roots.hpp>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <stdexcept>

namespace roeopt {
namespace {

namespace odeint = boost::numeric::odeint;

// Integrated state: y = [X~ (6), m~, lambda_m, Y (8 x 7, row-major)], Y = dy/du with
// u = [w (6), lambda_m0] (all six ROE costates; a planar problem uses a subset).
constexpr int base_size = 8;
constexpr int param_size = 7;
constexpr int full_size = base_size + base_size * param_size;
// Without the Jacobian only the base state is integrated: 8 components instead of 64.
template <bool Jac>
using state_of = std::array<double, Jac ? full_size : base_size>;
using sens_map = Eigen::Map<Eigen::Matrix<double, base_size, param_size, Eigen::RowMajor>>;
using const_sens_map = Eigen::Map<const Eigen::Matrix<double, base_size, param_size, Eigen::RowMajor>>;
using vec8 = Eigen::Matrix<double, base_size, 1>;
using row7 = Eigen::Matrix<double, 1, param_size>;
constexpr int idx_mass = 6;
constexpr int idx_lambda_m = 7;

// Non-dimensional model quantities at tau = n t.
struct scaled_model {
  const roe_model* model;
  double n;
  double eps;    // thrust scale
  double kappa;  // mass-rate scale
  vec6 w;        // scaled costates

  // B^ = n B(t) (6 x 3) and G^ = B^T L(t) n (3 x 6): the primer is (m0/c) G^ w.
  void matrices(double tau, mat63& bh, mat36& gh) const {
    bh = n * model->control_matrix(tau / n);
    gh = bh.transpose();
    gh.col(roe_l) += 1.5 * tau * gh.col(roe_a);  // lambda_a(t) = lambda_a0 + 1.5 n t lambda_l (eq. 121)
  }
  vec3 primer(double tau) const {
    mat63 bh;
    mat36 gh;
    matrices(tau, bh, gh);
    return gh * w;
  }
  // q . dq/dtau, whose sign is that of d|q|/dtau (one sine/cosine evaluation).
  double primer_growth(double tau) const {
    mat36 map, rate;
    model->primer_maps(tau / n, map, rate);
    return (n * map * w).dot(rate * w);
  }
  // c S = |q| / m~ - lambda_m (eq. 124 times c).
  double switching(double tau, double mt, double lambda_m) const { return primer(tau).norm() / mt - lambda_m; }
  // d(cS)/dtau = (q^ . dq/dtau) / m~ on burn and coast arcs alike: the mass and
  // mass-costate terms cancel on a burn arc (dm/dt = -T/c, dlambda_m/dt = T|p|/m^2).
  double switching_rate(double tau, double mt) const {
    mat36 map, rate;
    model->primer_maps(tau / n, map, rate);
    const vec3 q = n * map * w;
    const double qn = q.norm();
    if (qn == 0) return 0;
    return q.dot(rate * w) / (qn * mt);
  }

  // Right-hand side of the state (and, with the Jacobian, the variational equations, eq. 140).
  template <class State>
  void rhs(const State& y, State& dy, double tau, bool on) const {
    constexpr bool jac = std::tuple_size<State>::value == full_size;
    std::fill(dy.begin(), dy.end(), 0.0);
    dy[roe_l] = -1.5 * y[roe_a];  // A^ = A / n
    const double mt = y[idx_mass];
    mat63 bh;
    mat36 gh;
    vec3 qh = vec3::Zero();
    double qn = 0;
    if (on) {
      matrices(tau, bh, gh);
      const vec3 q = gh * w;
      qn = q.norm();
      if (qn > 0) qh = q / qn;
      const vec6 accel = eps / mt * (bh * qh);
      for (int i = 0; i < 6; ++i) dy[i] += accel(i);
      dy[idx_mass] = -kappa;
      dy[idx_lambda_m] = kappa * qn / (mt * mt);
    }
    if constexpr (jac) {
    const_sens_map sy(y.data() + base_size);
    sens_map sdy(dy.data() + base_size);
    sdy.row(roe_l) += -1.5 * sy.row(roe_a);
    if (on && qn > 0) {
      // d(accel)/dm~ times dm~/du
      const vec6 daccel_dm = -eps / (mt * mt) * (bh * qh);
      sdy.topRows<6>() += daccel_dm * sy.row(idx_mass);
      // d(accel)/dw: eps/m~ B^ (I - q^ q^T)/|q| G^
      const Eigen::Matrix3d proj = (Eigen::Matrix3d::Identity() - qh * qh.transpose()) / qn;
      sdy.topLeftCorner<6, 6>() += (eps / mt) * (bh * proj * gh);
      // lambda_m' = kappa |q| / m~^2
      sdy.row(idx_lambda_m) += (-2.0 * kappa * qn / (mt * mt * mt)) * sy.row(idx_mass);
      sdy.row(idx_lambda_m).head<6>() += (kappa / (mt * mt)) * (qh.transpose() * gh);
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

template <bool Jac>
struct system_functor {
  const scaled_model* sm;
  const bool* on;
  void operator()(const state_of<Jac>& y, state_of<Jac>& dy, double tau) const { sm->rhs(y, dy, tau, *on); }
};

}  // namespace

shooting_problem::shooting_problem(const transfer_problem& problem, const integration_settings& settings)
    : m_problem(problem), m_model(problem.chief), m_settings(settings) {
  problem.validate();
  const double n = m_model.mean_motion();
  const vec6 d = problem.required_change();
  m_length_scale_m = std::max({problem.roe_initial_m.lpNorm<Eigen::Infinity>(),
                               problem.roe_final_m.lpNorm<Eigen::Infinity>(), d.lpNorm<Eigen::Infinity>(), 1.0});
  m_thrust_scale = problem.initial_accel_mps2() / (n * n * m_length_scale_m);
  m_mass_rate_scale = problem.thrust_N / (problem.exhaust_velocity_mps * problem.mass_kg * n);
  m_costate_scale = problem.mass_kg * n / problem.exhaust_velocity_mps;
  m_tau_final = n * problem.duration_s;
}

vecx shooting_problem::unknowns_from_costates(const shooting_costates& costates) const {
  const int nd = m_problem.dimension;
  vecx u(nd + 1);
  u.head(nd) = costates.lambda0.head(nd) / m_costate_scale;
  u(nd) = costates.lambda_m0;
  return u;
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
  const vec3 p = m_model.primer_map(t_s) * costates.lambda0;
  return p.norm() / mass_kg - lambda_m / m_problem.exhaust_velocity_mps;
}

shooting_evaluation shooting_problem::evaluate(const vecx& unknowns, bool with_jacobian,
                                               const std::vector<double>& sample_times_s,
                                               const sample_observer& observer) const {
  return with_jacobian ? evaluate_impl<true>(unknowns, sample_times_s, observer)
                       : evaluate_impl<false>(unknowns, sample_times_s, observer);
}

template <bool with_jacobian>
shooting_evaluation shooting_problem::evaluate_impl(const vecx& unknowns, const std::vector<double>& sample_times_s,
                                                    const sample_observer& observer) const {
  using state_type = state_of<with_jacobian>;
  shooting_evaluation out;
  const int nd = m_problem.dimension;
  if (unknowns.size() != nd + 1) throw std::invalid_argument("shooting: wrong number of unknowns");
  if (!unknowns.allFinite()) {
    out.error = "non-finite shooting unknowns";
    return out;
  }
  const double n = m_model.mean_motion();
  scaled_model sm{&m_model, n, m_thrust_scale, m_mass_rate_scale, vec6::Zero()};
  sm.w.head(nd) = unknowns.head(nd);
  const double lambda_m0 = unknowns(nd);
  const double length = m_length_scale_m;

  state_type y{};
  for (int i = 0; i < 6; ++i) y[i] = m_problem.roe_initial_m(i) / length;
  y[idx_mass] = 1.0;
  y[idx_lambda_m] = lambda_m0;
  if constexpr (with_jacobian) sens_map(y.data() + base_size)(idx_lambda_m, 6) = 1.0;  // d lambda_m(0) / d lambda_m0

  const double tau_f = m_tau_final;
  auto consistent = [](double s, bool on_arc) { return on_arc ? s > 0 : s < 0; };
  bool on;
  {
    const double s0 = sm.switching(0.0, 1.0, lambda_m0);
    on = s0 > 0 || (s0 == 0 && sm.switching_rate(0.0, 1.0) > 0);
  }
  out.thrust_on_at_start = on;

  auto stepper = odeint::make_dense_output(m_settings.abs_tol, m_settings.rel_tol, m_settings.max_step_rad,
                                           odeint::runge_kutta_dopri5<state_type>());
  system_functor<with_jacobian> sys{&sm, &on};
  stepper.initialize(y, 0.0, std::min(0.01, tau_f));

  if (!observer) out.samples.reserve(sample_times_s.size());
  std::size_t next_sample = 0;
  auto emit_samples = [&](double until, bool inclusive, const auto& state_at) {
    while (next_sample < sample_times_s.size()) {
      const double tau_s = sample_times_s[next_sample] * n;
      if (tau_s > until || (!inclusive && tau_s == until)) break;
      state_type ys;
      state_at(std::max(tau_s, 0.0), ys);
      propagated_sample ps;
      ps.t_s = sample_times_s[next_sample];
      for (int i = 0; i < 6; ++i) ps.roe_m(i) = ys[i] * length;
      ps.mass_kg = ys[idx_mass] * m_problem.mass_kg;
      ps.lambda_m = ys[idx_lambda_m];
      ps.thrust_on = on;
      if (observer) observer(ps);
      else out.samples.push_back(ps);
      ++next_sample;
    }
  };

  double burn_start = on ? 0.0 : -1.0;
  double tau_arc_start = 0.0;  // start of the current arc (a switch, or 0)
  state_type ys{};
  int steps = 0;
  // A well-posed propagation takes a few hundred steps; a runaway iterate (huge
  // costates, chattering switches) is stopped early as an evaluation failure.
  const int max_steps = 200000;
  const std::size_t max_switches = 500;
  bool finished = false;
  while (!finished) {
    if (++steps > max_steps) {
      out.error = "integration exceeded the step limit";
      return out;
    }
    std::pair<double, double> span;
    try {
      span = stepper.do_step(sys);
    } catch (const std::exception& e) {
      out.error = std::string("integration failed: ") + e.what();
      return out;
    }
    const double t0 = span.first;
    const double t1 = std::min(span.second, tau_f);
    auto state_at = [&](double tau, state_type& s) { stepper.calc_state(tau, s); };
    auto switching_at = [&](double tau) {
      stepper.calc_state(tau, ys);
      return sm.switching(tau, ys[idx_mass], ys[idx_lambda_m]);
    };

    // Check points: quarter steps plus the extrema of |q| inside the step. Between
    // consecutive check points S is monotone (its rate is (q^ . q')/m~), so a sign
    // change there brackets exactly one switch.
    std::array<double, 16> checks{};
    int nchecks = 0;
    const int quarters = 4;
    double prev_tau = t0;
    double prev_g = sm.primer_growth(t0);
    for (int k = 1; k <= quarters; ++k) {
      const double tk = t0 + (t1 - t0) * k / quarters;
      const double gk = sm.primer_growth(tk);
      if ((prev_g < 0) != (gk < 0) && nchecks < 14) {
        auto g = [&](double tau) { return sm.primer_growth(tau); };
        boost::math::tools::eps_tolerance<double> tol(40);
        std::uintmax_t iters = 60;
        auto r = boost::math::tools::toms748_solve(g, prev_tau, tk, prev_g, gk, tol, iters);
        checks[nchecks++] = 0.5 * (r.first + r.second);
      }
      checks[nchecks++] = tk;
      prev_tau = tk;
      prev_g = gk;
    }

    double bracket_lo = t0, s_lo = 0;
    bool have_lo_value = false;
    double root = -1;
    for (int k = 0; k < nchecks; ++k) {
      const double tk = checks[k];
      const double sk = switching_at(tk);
      if (!consistent(sk, on)) {
        // Root between the last consistent point and tk. t0 counts as consistent: it is
        // either inside the current arc or the switch that started it (S = 0 there).
        if (!have_lo_value) s_lo = (t0 == tau_arc_start) ? 0.0 : switching_at(t0);
        if (s_lo == 0.0 || !consistent(s_lo, on)) {
          // S starts at zero: the root is the arc start itself only if S leaves with the
          // wrong sign at once, which cannot happen after a proper switch; bracket on t0.
          s_lo = on ? std::numeric_limits<double>::min() : -std::numeric_limits<double>::min();
        }
        boost::math::tools::eps_tolerance<double> tol(50);
        std::uintmax_t iters = 100;
        auto fs = [&](double tau) { return switching_at(tau); };
        auto r = boost::math::tools::toms748_solve(fs, bracket_lo, tk, s_lo, sk, tol, iters);
        root = 0.5 * (r.first + r.second);
        break;
      }
      bracket_lo = tk;
      s_lo = sk;
      have_lo_value = true;
    }

    if (root >= 0) {
      state_type yr;
      stepper.calc_state(root, yr);
      emit_samples(root, false, state_at);
      if constexpr (with_jacobian) {
        // Sensitivity jump (model.md sec. 5): Y+ = Y- + (f- - f+) dts/du, with
        // dts/du = -(dS/dy Y- + dS/du) / (dS/dtau).
        const double mt = yr[idx_mass];
        mat63 bh;
        mat36 gh;
        sm.matrices(root, bh, gh);
        const vec3 q = gh * sm.w;
        const double qn = q.norm();
        const double sdot = sm.switching_rate(root, mt);
        if (qn > 0 && sdot != 0) {
          sens_map sy(yr.data() + base_size);
          row7 ds_du = row7::Zero();
          ds_du.head<6>() = (q / qn).transpose() * gh / mt;
          Eigen::Matrix<double, 1, base_size> ds_dy = Eigen::Matrix<double, 1, base_size>::Zero();
          ds_dy(idx_mass) = -qn / (mt * mt);
          ds_dy(idx_lambda_m) = -1.0;
          const row7 dts_du = -(ds_dy * sy + ds_du) / sdot;
          const vec8 jump = sm.base_rhs(yr, root, on) - sm.base_rhs(yr, root, !on);
          sy += jump * dts_du;
        }
      }
      const double t_switch_s = root / n;
      out.switch_times_s.push_back(t_switch_s);
      if (out.switch_times_s.size() > max_switches) {
        out.error = "more than 500 switches (chattering iterate)";
        return out;
      }
      if (on) out.burn_time_s += t_switch_s - burn_start;
      on = !on;
      if (on) burn_start = t_switch_s;
      tau_arc_start = root;
      stepper.initialize(yr, root, std::max(stepper.current_time_step(), 1e-6));
      continue;
    }

    emit_samples(t1, true, state_at);
    if (span.second >= tau_f) {
      stepper.calc_state(tau_f, ys);
      finished = true;
    }
  }
  if (on) out.burn_time_s += m_problem.duration_s - burn_start;

  out.residual.resize(nd + 1);
  for (int i = 0; i < 6; ++i) out.roe_final_m(i) = ys[i] * length;
  out.mass_final_kg = ys[idx_mass] * m_problem.mass_kg;
  out.lambda_m_final = ys[idx_lambda_m];
  out.residual.head(nd) = (out.roe_final_m - m_problem.roe_final_m).head(nd);
  out.residual(nd) = out.lambda_m_final - 1.0;
  if (!out.residual.allFinite()) {
    out.error = "non-finite terminal state";
    return out;
  }
  if constexpr (with_jacobian) {
    const_sens_map sy(ys.data() + base_size);
    out.jacobian.resize(nd + 1, nd + 1);
    for (int c = 0; c <= nd; ++c) {
      const int pc = c < nd ? c : 6;  // column of lambda_m0 in Y
      for (int r = 0; r < nd; ++r) out.jacobian(r, c) = sy(r, pc) * length;
      out.jacobian(nd, c) = sy(idx_lambda_m, pc);
    }
  }
  out.ok = true;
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
