#pragma once
// Random transfers, shared by the robustness benchmark (tests/bench/random_bench.cpp)
// and the semi-analytic/Odeint cross-check (tests/burn_quadrature_test.cpp).
//
// A problem: a circular chief at 500-1500 km, deputy 100-500 kg, Isp 300-2300 s, 1-5
// revolutions, planar or 3D (one half each), ROE of up to +-1 km with a change scaled
// by 10^-3..1; the thrust 10^0.02..10^(0.02 + decades) times the problem's minimum
// thrust (the caller solves for that minimum: thrust_N is left at 1 mN).
#include <cmath>
#include <random>

#include "core/constants.hpp"
#include "ocp/problem.hpp"

namespace roeopt::test {

struct random_problem {
  transfer_problem problem;
  double revolutions = 0;
  double change_scale = 0;
  double thrust_ratio = 0;  // T / Tmin to apply once Tmin is known
};

inline random_problem draw_random_problem(std::mt19937& rng, double thrust_decades = 3) {
  std::uniform_real_distribution<double> uniform(0, 1);
  random_problem out;
  transfer_problem& p = out.problem;
  p.chief = chief_orbit::from_semi_major_axis(constants::earth_radius_m + 500e3 + 1000e3 * uniform(rng),
                                              constants::two_pi * uniform(rng));
  p.mass_kg = 100 + 400 * uniform(rng);
  p.exhaust_velocity_mps = 1000 * constants::g0 * (0.3 + 2 * uniform(rng));
  out.revolutions = 1 + 4 * uniform(rng);
  p.duration_s = out.revolutions * constants::two_pi / p.chief.mean_motion_rad_s;
  p.dimension = uniform(rng) < 0.5 ? 4 : 6;
  for (int i = 0; i < p.dimension; ++i) {
    p.roe_initial_m(i) = (uniform(rng) - 0.5) * 2000;
    p.roe_final_m(i) = (uniform(rng) - 0.5) * 2000;
  }
  out.change_scale = std::pow(10.0, -3 * uniform(rng));
  p.roe_final_m = p.roe_initial_m + out.change_scale * (p.roe_final_m - p.roe_initial_m);
  p.thrust_N = 1e-3;
  out.thrust_ratio = std::pow(10.0, 0.02 + thrust_decades * uniform(rng));
  return out;
}

}  // namespace roeopt::test
