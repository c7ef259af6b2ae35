#include "solve/impulsive.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/constants.hpp"
#include "core/enum_names.hpp"
#include "solve/barrier_method.hpp"
#include "solve/impulsive_dual.hpp"
#include "solve/nnls.hpp"
#include "solve/semi_infinite_kkt.hpp"

namespace roeopt {

// scaled_dual, its primer maxima and the small matrix types gmat, nvec, pvec.
using namespace impulsive_dual;

namespace {

// One impulse of the KKT system: its scaled time phi (s), scaled magnitude, and whether
// its time is an unknown (interior of [0, tf] in a free-time problem) or fixed.
using candidate = tight_point;

matx influence_columns(const scaled_dual& model, const nvec& x, const std::vector<candidate>& cands) {
  matx cols(model.cols(), static_cast<Eigen::Index>(cands.size()));
  for (std::size_t k = 0; k < cands.size(); ++k) {
    const gmat g = model.g(cands[k].s);
    const pvec p = g * x;
    cols.col(static_cast<Eigen::Index>(k)) = g.transpose() * (p / std::max(p.norm(), 1e-300));
  }
  return cols;
}

// Turns the scaled solution into SI impulses and runs every check of the options.
impulsive_result assemble(const transfer_problem& problem, const impulsive_options& options, const scaled_dual& model,
                          const nvec& x, const std::vector<candidate>& cands, const nvec& d, double max_primer_on_set,
                          double max_primer_continuous, double time_tolerance_s, bool sort_by_time) {
  impulsive_result r;
  const double n = model.mean_motion();
  const double scale = n * d.norm();  // scaled magnitude -> m/s
  r.nu = vec6::Zero();
  r.nu.head(model.cols()) = n * x;
  r.max_primer_norm = max_primer_continuous;
  r.time_tolerance_s = time_tolerance_s;
  const planner_model& roe = model.planner();
  vec6 produced = vec6::Zero();
  double total = 0;
  for (const auto& cd : cands) {
    impulse imp;
    imp.time_s = cd.s / n;
    imp.arg_latitude_rad = roe.arg_latitude(imp.time_s);
    const pvec p = model.g(cd.s) * x;
    imp.primer_norm = p.norm();
    const double magnitude = std::max(cd.a, 0.0) * scale;
    const pvec dir = imp.primer_norm > 0 ? pvec(p / imp.primer_norm) : pvec(pvec::Zero(p.size()));
    imp.dv_rtn_mps.head(model.rows()) = magnitude * dir;
    imp.dv_mps = imp.dv_rtn_mps.norm();
    if (imp.dv_mps > 0) {
      imp.alpha_deg = std::atan2(imp.dv_rtn_mps(0), imp.dv_rtn_mps(1)) / constants::deg;
      imp.beta_deg = std::asin(std::clamp(imp.dv_rtn_mps(2) / imp.dv_mps, -1.0, 1.0)) / constants::deg;
    }
    produced += roe.final_influence(imp.time_s, problem.duration_s) * imp.dv_rtn_mps;
    total += imp.dv_mps;
    r.impulses.push_back(imp);
  }
  if (sort_by_time)
    std::sort(r.impulses.begin(), r.impulses.end(),
              [](const impulse& lhs, const impulse& rhs) { return lhs.time_s < rhs.time_s; });
  vec6 d6 = vec6::Zero();
  d6.head(model.cols()) = d;
  // Over the problem's own components, as the solver's terminal error (a planar J2 plant
  // drifts diy through da, which the planar problem neither targets nor controls).
  r.residual_m = (produced - d6).head(model.cols()).lpNorm<Eigen::Infinity>();
  r.delta_v_mps = total;
  // Weak duality needs a feasible nu: divide by the largest primer norm found.
  r.dual_bound_mps = n * x.dot(d) / std::max(1.0, max_primer_on_set);
  r.relative_gap = total > 0 ? (total - r.dual_bound_mps) / total : 0.0;
  const bool gap_ok = std::abs(r.relative_gap) <= options.gap_tolerance;
  const bool residual_ok = r.residual_m <= options.residual_tolerance * d.norm();
  const bool primer_ok = max_primer_on_set <= 1.0 + options.primer_tolerance;
  r.status = gap_ok && residual_ok && primer_ok ? impulsive_status::converged : impulsive_status::failed;
  r.message = std::string(gap_ok ? "" : "duality gap above tolerance; ") +
              (residual_ok ? "" : "end-point residual above tolerance; ") +
              (primer_ok ? "" : "primer bound violated; ");
  if (r.message.empty())
    r.message = "converged";
  else
    r.message.resize(r.message.size() - 2);  // the last "; "
  return r;
}

}  // namespace

namespace {

constexpr auto impulsive_status_names =
    make_enum_names(std::pair{impulsive_status::failed, "failed"}, std::pair{impulsive_status::converged, "converged"},
                    std::pair{impulsive_status::infeasible, "infeasible"});

}  // namespace

const char* to_string(impulsive_status status) { return impulsive_status_names.name(status); }
std::optional<impulsive_status> impulsive_status_from_string(const std::string& text) {
  return impulsive_status_names.parse(text);
}

void impulsive_options::validate() const {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(what);
  };
  require(grid_points_per_rev >= 16, "impulsive.grid_points_per_rev must be >= 16");
  require(search_points_per_rev >= 64, "impulsive.search_points_per_rev must be >= 64");
  require(std::isfinite(primer_tolerance) && primer_tolerance > 0, "impulsive.primer_tolerance must be positive");
  require(std::isfinite(time_tolerance_s) && time_tolerance_s > 0, "impulsive.time_tolerance_s must be positive");
  require(std::isfinite(gap_tolerance) && gap_tolerance > 0, "impulsive.gap_tolerance must be positive");
  require(std::isfinite(residual_tolerance) && residual_tolerance > 0, "impulsive.residual_tolerance must be positive");
  require(max_exchange_iterations >= 1, "impulsive.max_exchange_iterations must be >= 1");
  require(max_newton_iterations >= 1, "impulsive.max_newton_iterations must be >= 1");
}

double impulsive_propellant_kg(double mass_kg, double delta_v_mps, double isp_s) {
  return mass_kg * (1.0 - std::exp(-delta_v_mps / (isp_s * constants::g0)));
}

double impulsive_primer_norm(const transfer_problem& problem, const vec6& nu, double t_s) {
  const scaled_dual model(problem);
  const nvec x = nu.head(model.cols()) / model.mean_motion();
  return std::sqrt(model.primer_sq(x, model.mean_motion() * t_s));
}

namespace {

impulsive_result trivial_result() {
  impulsive_result r;
  r.status = impulsive_status::converged;
  r.message = "no change required: X(tf) = Xf without impulses";
  r.delta_v_mps = r.dual_bound_mps = r.relative_gap = r.residual_m = 0;
  r.max_primer_norm = 0;
  r.time_tolerance_s = 0;
  r.nu = vec6::Zero();
  return r;
}

// Whether c lies in the span of the columns of G(phi_k)^T: if not, no impulses at those
// times produce d, and the dual is unbounded.
bool reachable(const scaled_dual& model, const std::vector<double>& phis, const nvec& c) {
  const int dim = model.cols();
  matx span(dim, static_cast<Eigen::Index>(model.rows() * phis.size()));
  for (std::size_t k = 0; k < phis.size(); ++k)
    span.block(0, static_cast<Eigen::Index>(model.rows() * k), dim, model.rows()) = model.g(phis[k]).transpose();
  const vecx reach = span * span.completeOrthogonalDecomposition().solve(vecx(c));
  return (reach - vecx(c)).lpNorm<Eigen::Infinity>() <= 1e-9;
}

impulsive_result infeasible_result(const std::string& message) {
  impulsive_result r;
  r.status = impulsive_status::infeasible;
  r.message = message;
  return r;
}

}  // namespace

namespace {

// The finite dual after its exchange steps: the last barrier solution, the continuous
// maxima of its primer norm, and the constraint points used.
struct exchanged_dual {
  barrier_solution bs;
  std::vector<primer_maximum> maxima;
  std::vector<double> gs_phi;
  int exchanges = 0;
};

// Finite dual on a grid of `cells` cells, then exchange: add the continuous-time maxima
// of |M^T nu| that violate the bound until none does (semi-infinite dual of model.md
// sec. 6). bs.outcome tells whether the last finite dual converged.
exchanged_dual exchange_dual(const scaled_dual& model, const nvec& c, const impulsive_options& options, int cells,
                             double barrier_gap, double exchange_tolerance, double tol_phi, int centring_steps) {
  exchanged_dual out;
  std::vector<gmat> gs;
  std::vector<double>& gs_phi = out.gs_phi;
  // Each segment where impulses may sit (all of [0, phi_f] without a restriction) at
  // the spacing of `cells` over [0, phi_f] or finer, both its ends included.
  const double spacing = model.phi_final() / cells;
  for (const auto& [lo, hi] : model.segments()) {
    const int count = std::max(1, static_cast<int>(std::ceil((hi - lo) / spacing - 1e-9)));
    for (int i = 0; i <= count; ++i) gs_phi.push_back(lo + (hi - lo) * i / count);
  }
  gs.reserve(gs_phi.size());
  for (double phi : gs_phi) gs.push_back(model.g(phi));
  while (out.exchanges < options.max_exchange_iterations) {
    out.bs = solve_barrier(gs, c, barrier_gap, centring_steps);
    ++out.exchanges;
    if (out.bs.outcome != barrier_outcome::converged) return out;
    out.maxima = local_maxima(model, out.bs.x, options.search_points_per_rev, tol_phi);
    if (largest(out.maxima) <= 1.0 + exchange_tolerance) break;
    for (const auto& m : out.maxima)
      if (m.value > 1.0) {
        gs.push_back(model.g(m.phi));
        gs_phi.push_back(m.phi);
      }
  }
  return out;
}

// A basic primal on the candidate set: NNLS over the influence columns, the candidates
// it uses (at most dim) with their magnitudes, in time order; `residual` its largest
// entry of the residual.
std::vector<candidate> basic_solution(const scaled_dual& model, const nvec& x, const nvec& c,
                                      const std::vector<candidate>& set, double& residual) {
  const matx cols = influence_columns(model, x, set);
  const vecx a = nnls(cols, vecx(c));
  residual = (cols * a - vecx(c)).lpNorm<Eigen::Infinity>();
  std::vector<candidate> out;
  for (std::size_t k = 0; k < set.size(); ++k)
    if (a(static_cast<Eigen::Index>(k)) > 0) {
      out.push_back(set[k]);
      out.back().a = a(static_cast<Eigen::Index>(k));
    }
  std::sort(out.begin(), out.end(), [](const candidate& l, const candidate& r) { return l.s < r.s; });
  return out;
}

// The two polishes share one active-set exchange (exchange_active_set in
// semi_infinite_kkt.hpp) and differ in what it lets in, and when it stops: free times
// merge and admit every continuous-time maximum that violates the bound; a fixed
// scheme's times admit only themselves, the worst one a round.

// Polish of the free-time optimum: every continuous-time maximum of the primer norm
// above 1 + primer_tolerance / 2 that no point is within 1e-7 rad of is let in, until
// the largest is within 1 + primer_tolerance. `maxima` ends as those of the last x.
bool polish(const scaled_dual& model, const nvec& c, const impulsive_options& options, double tol_phi,
            std::vector<candidate>& work, nvec& x, std::vector<primer_maximum>& maxima, int& newton_iterations) {
  auto admit_maxima = [&](const nvec& x_now, std::vector<candidate>& points) {
    maxima = local_maxima(model, x_now, options.search_points_per_rev, tol_phi);
    if (largest(maxima) <= 1.0 + options.primer_tolerance) return false;
    for (const auto& m : maxima) {
      if (m.value <= 1.0 + 0.5 * options.primer_tolerance) continue;
      bool known = false;
      for (const auto& cd : points) known = known || std::abs(cd.s - m.phi) < 1e-7;
      if (!known) points.push_back({m.phi, 0.0, !m.end_point});
    }
    return true;
  };
  return exchange_active_set(model, c, options.max_newton_iterations, 20, true, work, x, newton_iterations,
                             admit_maxima);
}

// The polished optimum: the impulses the polish kept, their times known to the bracket
// of the final nu's maxima.
impulsive_result polished_result(const transfer_problem& problem, const impulsive_options& options,
                                 const scaled_dual& model, const nvec& x, const std::vector<candidate>& work,
                                 const std::vector<primer_maximum>& maxima, const nvec& d) {
  const double n = model.mean_motion();
  // Drop impulses the polish drove to zero; keep the rest in time order.
  double sum = 0;
  for (const auto& cd : work) sum += std::max(cd.a, 0.0);
  std::vector<candidate> kept;
  for (const auto& cd : work)
    if (cd.a > 1e-12 * sum) kept.push_back(cd);
  // Time accuracy: each interior impulse against the bracketed maximum of the final nu.
  double tol_s = 0;
  for (const auto& cd : kept) {
    if (!cd.s_free) continue;
    double best = std::numeric_limits<double>::infinity();
    for (const auto& m : maxima)
      if (!m.end_point) best = std::min(best, std::abs(m.phi - cd.s) + m.bracket_rad);
    tol_s = std::max(tol_s, best / n);
  }
  return assemble(problem, options, model, x, kept, d, largest(maxima), largest(maxima), tol_s, true);
}

// The basic NNLS solution with the feasible nu, when the polish failed; `max_primer`:
// the continuous maximum of x_feasible's primer.
impulsive_result basic_result(const transfer_problem& problem, const impulsive_options& options,
                              const scaled_dual& model, const nvec& x_feasible, const std::vector<candidate>& basic,
                              const std::vector<primer_maximum>& maxima, const nvec& d, int cells, double max_primer) {
  const double n = model.mean_motion();
  // The polish failed (typically a degenerate optimum: a primer norm flat at 1, or
  // several optimal impulse sets): report the basic NNLS solution with the feasible nu.
  // Its times are tight points of x_feasible, known to the bracket width or grid cell.
  double tol_s = 0;
  for (const auto& cd : basic) {
    double best = model.phi_final() / cells;
    for (const auto& m : maxima)
      if (std::abs(m.phi - cd.s) < 1e-9) best = m.bracket_rad;
    if (cd.s_free) tol_s = std::max(tol_s, best / n);
  }
  impulsive_result r = assemble(problem, options, model, x_feasible, basic, d, 1.0, max_primer, tol_s, true);
  r.message = (r.status == impulsive_status::converged ? "converged (degenerate optimum, KKT polish skipped)"
                                                       : "KKT polish failed; " + r.message);
  return r;
}

// One attempt at the free-time optimum. The finite dual only has to give the KKT polish
// the right active set, so the first attempt uses a loose barrier gap and exchange
// tolerance (fast); if the polish fails, solve_impulsive retries with tight ones, then
// with every barrier parameter fully centred (barrier_method.hpp).
impulsive_result solve_impulsive_attempt(const transfer_problem& problem, const impulsive_options& options,
                                         double barrier_gap, double exchange_tolerance,
                                         int centring_steps = fast_centring_steps) {
  const scaled_dual model(problem);
  const int dim = model.cols();
  const double n = model.mean_motion();
  const nvec d = problem.required_change().head(dim);
  if (d.norm() == 0) return trivial_result();
  const nvec c = d / d.norm();
  const double tol_phi = options.time_tolerance_s * n;
  if (model.segments().empty()) return infeasible_result("no thrust is available at any time of the transfer (nu = 0)");

  const int cells =
      std::max(8, static_cast<int>(std::ceil(model.phi_final() / constants::two_pi * options.grid_points_per_rev)));
  exchanged_dual dual =
      exchange_dual(model, c, options, cells, barrier_gap, exchange_tolerance, tol_phi, centring_steps);
  if (dual.bs.outcome != barrier_outcome::converged) {
    // Where the thrust is restricted, the impulses' times may not span d at all.
    if (model.restricted() && !reachable(model, dual.gs_phi, c)) {
      impulsive_result r = infeasible_result("no impulses where thrust is available (nu > 0) produce the change d");
      r.exchange_iterations = dual.exchanges;
      return r;
    }
    impulsive_result r;
    r.message = "the finite dual did not converge (is the transfer reachable with impulses?)";
    r.exchange_iterations = dual.exchanges;
    return r;
  }
  const barrier_solution& bs = dual.bs;
  std::vector<primer_maximum>& maxima = dual.maxima;
  // Dividing by the largest primer norm makes nu feasible in continuous time, so
  // n |d| c^T x_feasible is a certified lower bound even if the polish below fails.
  const double barrier_max = std::max(largest(maxima), 1.0);
  const nvec x_feasible = bs.x / barrier_max;
  const double feasible_max_primer = largest(maxima) / barrier_max;  // 1 unless bs.x is strictly feasible

  // Candidate impulses: every point where the bound is tight to 1e-6 (continuous maxima
  // and constraint points). Any non-negative combination of tight columns costs
  // sum a_k = c^T x (model.md sec. 6 complementarity), so NNLS over them gives a basic
  // (at most dim impulses) near-optimal primal even when the optimum is not unique.
  std::vector<candidate> tight;
  for (const auto& m : maxima)
    if (m.value / barrier_max >= 1.0 - 1e-6) tight.push_back({m.phi, 0.0, !m.end_point});
  int newton_iterations = 0;

  // First from the isolated maxima alone (the generic case: at most dim impulses whose
  // directions are only as good as the finite dual, hence a loose residual); if that
  // fails, the primer norm may be (nearly) flat at 1 over whole arcs (e.g. a pure da
  // change, where M^T nu is constant): add the tight constraint points away from the
  // maxima (closer ones would duplicate them) and try again.
  double basic_residual = 0;
  std::vector<candidate> basic = basic_solution(model, x_feasible, c, tight, basic_residual);
  std::vector<candidate> work = basic;
  nvec x = bs.x;
  bool polished = polish(model, c, options, tol_phi, work, x, maxima, newton_iterations);
  if (!polished) {
    const double cell = model.phi_final() / cells;
    for (double phi : dual.gs_phi) {
      if (std::sqrt(model.primer_sq(x_feasible, phi)) < 1.0 - 1e-6) continue;
      bool near = false;
      for (const auto& cd : tight) near = near || std::abs(cd.s - phi) < 2.0 * cell;
      if (!near) tight.push_back({phi, 0.0, false});
    }
    double augmented_residual = 0;
    std::vector<candidate> augmented = basic_solution(model, x_feasible, c, tight, augmented_residual);
    if (augmented_residual < basic_residual) basic = augmented;
    work = basic;
    x = bs.x;
    polished = polish(model, c, options, tol_phi, work, x, maxima, newton_iterations);
  }

  if (!polished && options.end_subset_polish) {
    // Near the free drift the impulses sit at or a few hundredths of a radian inside the
    // ends, where |M^T nu| has two maxima equal to within 1e-9 that neither the finite
    // dual nor the maxima of a two-impulse Newton resolve, and an impulse whose magnitude
    // tends to zero leaves the KKT Newton singular. Start the polish from each subset of
    // the basic end impulses and a free one three grid cells inside each such end (the
    // Newton moves it to the maximum), smallest first, until one converges.
    const double cell = model.phi_final() / cells;
    std::vector<candidate> pool;
    for (const auto& cd : basic) {
      pool.push_back(cd);
      if (cd.s_free) continue;
      if (cd.s <= 0.5 * cell) pool.push_back({3 * cell, cd.a, true});
      if (cd.s >= model.phi_final() - 0.5 * cell) pool.push_back({model.phi_final() - 3 * cell, cd.a, true});
    }
    const std::size_t subsets = pool.size() > basic.size() && pool.size() <= 8 ? (std::size_t{1} << pool.size()) : 0;
    for (std::size_t size = 1; size <= pool.size() && !polished; ++size)
      for (std::size_t mask = 1; mask < subsets && !polished; ++mask) {
        std::size_t members = 0;
        for (std::size_t k = 0; k < pool.size(); ++k) members += mask >> k & 1;
        if (members != size) continue;
        work.clear();
        for (std::size_t k = 0; k < pool.size(); ++k)
          if (mask >> k & 1) work.push_back(pool[k]);
        x = bs.x;
        polished = polish(model, c, options, tol_phi, work, x, maxima, newton_iterations);
      }
  }
  impulsive_result r =
      polished ? polished_result(problem, options, model, x, work, maxima, d)
               : basic_result(problem, options, model, x_feasible, basic, maxima, d, cells, feasible_max_primer);
  r.exchange_iterations = dual.exchanges;
  r.newton_iterations = newton_iterations;
  return r;
}

}  // namespace

namespace {

impulsive_result solve_on_segments(const transfer_problem& problem, const impulsive_options& options) {
  impulsive_result r = solve_impulsive_attempt(problem, options, 1e-7, 1e-6);
  if (r.status == impulsive_status::converged) return r;
  impulsive_result tight = solve_impulsive_attempt(problem, options, 1e-10, 1e-9);
  tight.exchange_iterations += r.exchange_iterations;
  tight.newton_iterations += r.newton_iterations;
  if (tight.status == impulsive_status::converged) return tight;
  impulsive_result centred = solve_impulsive_attempt(problem, options, 1e-10, 1e-9, full_centring_steps);
  centred.exchange_iterations += tight.exchange_iterations;
  centred.newton_iterations += tight.newton_iterations;
  return centred;
}

}  // namespace

impulsive_result solve_impulsive(const transfer_problem& problem, const impulsive_options& options) {
  problem.validate_geometry();
  options.validate();
  if (!problem.thrust_restricted()) return solve_on_segments(problem, options);
  // The unrestricted answer first: where all its impulses are where nu > 0, its primal is
  // one of the masked problem's and its nu satisfies the masked bound (a subset of its
  // constraints), with the same gap: it is the masked answer. The masked dual's own
  // answer there is an equal optimum of a degenerate dual at best, and starts the
  // solver's rescues elsewhere (two points of the SSO J2 map at RAAN 0 failed from it).
  transfer_problem full = problem;
  full.availability.reset();
  impulsive_result free = solve_on_segments(full, options);
  const scaled_dual model(problem);
  const bool lit = std::all_of(free.impulses.begin(), free.impulses.end(), [&](const impulse& k) {
    return !(k.dv_mps > 0) || model.available(model.mean_motion() * k.time_s);
  });
  if (lit && free.nu.allFinite()) return free;
  impulsive_result masked = solve_on_segments(problem, options);
  masked.exchange_iterations += free.exchange_iterations;
  masked.newton_iterations += free.newton_iterations;
  return masked;
}

namespace {

// The optimal magnitudes on fixed times: the exchange from the barrier's active times
// and estimates, with the most violated inactive time (above 1 + primer_tolerance) let
// in, one a round, until the primer bound holds at every time; each point's label is its
// time's index (a time may be given twice: the index, not the time, says which is in).
// False when the Newton fails or the rounds run out; x and a_all (one per time, 0 where
// inactive) as the last round left them.
bool polish_fixed_scheme(const scaled_dual& model, const nvec& c, const impulsive_options& options,
                         const std::vector<double>& phis, const barrier_solution& bs, const std::vector<int>& active,
                         nvec& x, std::vector<double>& a_all, int& newton_iterations) {
  std::vector<candidate> work;
  work.reserve(active.size());
  for (int k : active) work.push_back({phis[k], bs.primal_magnitude[k], false, k});
  auto admit_worst_time = [&](const nvec& x_now, std::vector<candidate>& points) {
    int violated = -1;
    double worst_value = 1.0 + options.primer_tolerance;
    for (std::size_t k = 0; k < phis.size(); ++k) {
      const double v = std::sqrt(model.primer_sq(x_now, phis[k]));
      const bool inactive = std::none_of(points.begin(), points.end(),
                                         [&](const candidate& cd) { return cd.label == static_cast<int>(k); });
      if (inactive && v > worst_value) {
        worst_value = v;
        violated = static_cast<int>(k);
      }
    }
    if (violated < 0) return false;
    points.push_back({phis[violated], 0.0, false, violated});
    return true;
  };
  const int max_rounds = 2 * static_cast<int>(phis.size()) + 4;
  const bool polished = exchange_active_set(model, c, options.max_newton_iterations, max_rounds, false, work, x,
                                            newton_iterations, admit_worst_time);
  std::fill(a_all.begin(), a_all.end(), 0.0);
  for (const auto& cd : work) a_all[cd.label] = cd.a;
  return polished;
}

}  // namespace

impulsive_result evaluate_fixed_scheme(const transfer_problem& problem, const std::vector<double>& times_s,
                                       const impulsive_options& options) {
  problem.validate_geometry();
  options.validate();
  if (times_s.empty()) throw std::invalid_argument("impulse times: the list is empty");
  const scaled_dual model(problem);
  const int dim = model.cols();
  const double n = model.mean_motion();
  std::vector<double> phis;
  for (std::size_t k = 0; k < times_s.size(); ++k) {
    const double t = times_s[k];
    // A time rounded from a printed value may exceed tf by a few ulps; beyond that it is misuse.
    if (!std::isfinite(t) || t < -1e-9 * problem.duration_s || t > problem.duration_s * (1 + 1e-9))
      throw std::invalid_argument("impulse times[" + std::to_string(k) + "] must lie in [0, duration]");
    phis.push_back(n * std::clamp(t, 0.0, problem.duration_s));
    if (!model.available(phis.back()))
      throw std::invalid_argument("impulse times[" + std::to_string(k) + "] = " + std::to_string(t) +
                                  " s falls where no thrust is available (nu = 0: the Earth's shadow)");
    // Two impulses at one time are one impulse: the scheme's KKT system is then singular
    // (the two columns of M are equal) and its polish fails, so the input is refused.
    for (std::size_t j = 0; j < k; ++j)
      if (phis[j] == phis[k])
        throw std::invalid_argument("impulse times[" + std::to_string(k) + "] repeats times[" + std::to_string(j) +
                                    "]: give each impulse time once");
  }
  const nvec d = problem.required_change().head(dim);
  if (d.norm() == 0) {
    impulsive_result r = trivial_result();
    for (double phi : phis) {
      impulse imp;
      imp.time_s = phi / n;
      imp.arg_latitude_rad = problem.planner()->arg_latitude(imp.time_s);
      r.impulses.push_back(imp);
    }
    return r;
  }
  const nvec c = d / d.norm();
  const double tol_phi = options.time_tolerance_s * n;

  // Reachability: c must lie in the span of the columns of M(t_k), else the dual is unbounded.
  if (!reachable(model, phis, c)) return infeasible_result("these impulse times cannot produce the required change d");

  std::vector<gmat> gs;
  gs.reserve(phis.size());
  for (double phi : phis) gs.push_back(model.g(phi));
  const barrier_solution bs = solve_barrier(gs, c, 1e-11);
  if (bs.outcome != barrier_outcome::converged) {
    impulsive_result r;
    r.message = "the finite dual of the fixed scheme did not converge";
    return r;
  }
  // The barrier's primal estimate tells which impulses are active.
  double est_sum = 0;
  for (double a : bs.primal_magnitude) est_sum += a;
  std::vector<int> active;
  for (std::size_t k = 0; k < phis.size(); ++k)
    if (bs.primal_magnitude[k] > 1e-8 * est_sum) active.push_back(static_cast<int>(k));

  nvec x = bs.x;
  int newton_iterations = 0;
  std::vector<double> a_all(phis.size(), 0.0);
  const bool polished = polish_fixed_scheme(model, c, options, phis, bs, active, x, a_all, newton_iterations);
  if (!polished) {
    x = bs.x;
    a_all = bs.primal_magnitude;
  }
  std::vector<candidate> all;
  double on_set = 0;
  for (std::size_t k = 0; k < phis.size(); ++k) {
    all.push_back({phis[k], std::max(a_all[k], 0.0), false});
    on_set = std::max(on_set, std::sqrt(model.primer_sq(x, phis[k])));
  }
  const double continuous = largest(local_maxima(model, x, options.search_points_per_rev, tol_phi));
  impulsive_result r = assemble(problem, options, model, x, all, d, on_set, std::max(on_set, continuous), 0.0, false);
  if (!polished && r.status != impulsive_status::converged) r.message = "KKT polish failed; " + r.message;
  r.exchange_iterations = 1;
  r.newton_iterations = newton_iterations;
  return r;
}

}  // namespace roeopt
