#pragma once
// The steps of solve() (solve/solver.cpp, method.md), internal to src/solve: step
// 1's feasibility decision (minimum_thrust.cpp, next to the bracket it reads), the exact
// search from a guess or the convex companion (exact_search.cpp: steps 2-4) and the
// rescues that follow when it fails (rescues.cpp: the multiple-arc Newton on a burn
// structure, the impulsive seed, a singular transfer's schedule, the smoothing homotopy,
// the continuation in thrust). Step 5 is verification.hpp, step 6 certificate.hpp.
#include <optional>

#include "ocp/shooting.hpp"
#include "solve/convex_dual.hpp"
#include "solve/damped_newton.hpp"
#include "solve/impulsive.hpp"
#include "solve/singular_arc.hpp"
#include "solve/solver.hpp"

namespace roeopt::solve_steps {

// The Odeint and panel settings the options ask for.
integration_settings integration_from(const solver_options& options);
// The damped Newton of the options (eqs. 143-145).
newton_settings newton_from(const solver_options& options);
// One tolerance per residual of the shooting: position_tolerance_m for the ROE, then
// mass_costate_tolerance for lambda_m(tf) - 1.
vecx shooting_tolerances(const shooting_problem& shooting, const solver_options& options);
// A shooting evaluation as the damped Newton's (residual, Jacobian, or the error).
newton_evaluation as_newton_evaluation(const shooting_evaluation& ev);
// Costates from the convex companion's nu (model.md sec. 6).
shooting_costates costates_from_dual(const transfer_problem& problem, const convex_companion& companion,
                                     const vecx& nu);

// Step 1's decision (method.md, step 1): infeasible below the minimum thrust's bracket,
// undecided inside it (the reach limit); true if that ends the solve, with r's status,
// termination and message set.
bool decided_by_reach(const transfer_problem& problem, const min_thrust_solution& reach, solve_result& r);

// One damped-Newton run of the exact shooting from one start, with its outcome.
struct shooting_attempt {
  newton_outcome newton;
  // The propagation at newton.unknowns when Newton's last evaluation was there (it
  // usually is): the result is filled from it instead of propagating once more.
  std::optional<shooting_evaluation> at_unknowns;
  // The thrust schedule of a singular transfer (solve/singular_arc.hpp), which the
  // costates do not determine; every propagation of the answer follows it.
  std::optional<burn_structure> prescribed;
  bool converged() const { return newton.status == newton_status::converged; }
};

// One damped-Newton run (Levenberg-Marquardt if asked) of the exact shooting from `start`.
// Near the free drift the companion's start can sit on or next to the no-thrust
// plateau: its primer peaks within the smoothing's accuracy of the threshold, while the
// burns need an excess of ~1e-9 of it (burn length ~ sqrt of the excess). If the start's
// burn time is under half of `burn_time_s` (the companion's delta-v over the thrust
// acceleration), its costates are scaled up by 1 + delta, delta found by doubling then
// bisection in log(delta), until the burn time is within a factor 2 of it; otherwise
// (every start with burns of the right size, the thesis's cases among them) unchanged.
shooting_costates lifted_onto_burns(const shooting_problem& shooting, const shooting_costates& start,
                                    double burn_time_s);

shooting_attempt run_shooting(const shooting_problem& shooting, const solver_options& options,
                              const shooting_costates& start, const newton_settings& settings, bool levenberg = false);

// The outcome of the exact indirect solve without thrust continuation (search_exact):
// from the user's guess if any, else (or if that fails) from the convex companion, then
// the monotone rescue; the best attempt and how it was reached.
struct search_outcome {
  std::optional<shooting_attempt> attempt;
  dual_solution dual;
  int iterations = 0;
  phase_iterations phases;             // their total is `iterations`
  solve_path path = solve_path::none;  // of the converged attempt
  bool warm_started = false;
  int warm_start_index = -1;  // solve_result::warm_start_index
  bool converged() const { return attempt && attempt->converged(); }
};

// The impulsive optimum (solve/impulsive.hpp), computed once when a cold start fails:
// for the singular test and the impulsive seed.
class impulsive_optimum {
 public:
  explicit impulsive_optimum(const shooting_problem& shooting) : m_shooting(shooting) {}
  // On a first grid of 64 points a revolution (not the 720 of `roeopt impulsive`): the
  // exchange steps still add every continuous-time maximum of the primer, so the answer
  // is as exact, but the barrier over 720 a revolution took 1.3-2.4 s on singular duals,
  // whose primer is maximal everywhere (0.01 s at 64; the same delta-v to 9 digits and
  // the same flatness, 1e-15, on the ten singular random problems).
  const impulsive_result& result() {
    if (!m_result) {
      impulsive_options options;
      options.grid_points_per_rev = 64;
      options.search_points_per_rev = 256;
      options.end_subset_polish = false;  // impulsive_options: a worse seed near the free drift
      m_result = solve_impulsive(m_shooting.problem(), options);
    }
    return *m_result;
  }
  // A singular transfer (solve/singular_arc.hpp) is recognised by its impulsive dual:
  // |M(t)^T nu| constant over [0, tf]. Then S = 0 throughout.
  bool singular() {
    if (!m_singular) m_singular = is_singular(m_shooting, result());
    return *m_singular;
  }

 private:
  const shooting_problem& m_shooting;
  std::optional<impulsive_result> m_result;
  std::optional<bool> m_singular;
};

// The exact indirect solve without the rescues: from the guess if any, else (or if that
// fails) from the companion, refined up to 3 times, then monotone and LM. With
// `impulsive`, a singular transfer stops it after the first level (solve() solves its
// schedule instead).
search_outcome search_exact(const transfer_problem& problem, const solver_options& options,
                            const convex_companion& companion, const shooting_problem& shooting,
                            const std::optional<costate_guess>& guess, double min_thrust_N,
                            impulsive_optimum* impulsive);

// The rescues (rescues.cpp, where each is explained and measured).
std::optional<shooting_attempt> solve_structure(const shooting_problem& shooting, const solver_options& options,
                                                const vecx& unknowns, const burn_structure& structure, int& iterations);
std::optional<shooting_attempt> impulsive_seed(const transfer_problem& problem, const solver_options& options,
                                               const shooting_problem& shooting, const impulsive_result& impulses,
                                               int& iterations);
std::optional<shooting_attempt> singular_schedule(const solver_options& options, const shooting_problem& shooting,
                                                  const impulsive_result& impulses, int& iterations);
std::optional<shooting_attempt> smoothing_rescue(const shooting_problem& shooting, const solver_options& options,
                                                 const shooting_costates& start, int& iterations);
search_outcome continue_in_thrust(const transfer_problem& problem, const solver_options& options, double min_thrust_N);

// The rescues of a failed exact search (method.md, step 4), in order until one
// converges: a singular transfer's schedule alone, else the smoothing homotopy (from the
// companion's dual), the impulsive seed (from 20 Tmin) and the continuation in thrust.
// Each one's iterations are added to `search`, in all and in its phase.
void run_rescues(const transfer_problem& problem, const solver_options& options, const convex_companion& companion,
                 const shooting_problem& shooting, double min_thrust_N, impulsive_optimum& impulsive,
                 search_outcome& search);

}  // namespace roeopt::solve_steps
