// The Sun, the shadow and the thrust availability (dynamics/sun_ephemeris.hpp,
// dynamics/eclipse.hpp, dynamics/thrust_availability.hpp): against a published Sun
// position, the closed-form eclipse fraction of a circular orbit, and a plain bisection
// of the shadow function.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>

#include "core/constants.hpp"
#include "dynamics/eclipse.hpp"
#include "dynamics/sun_ephemeris.hpp"
#include "dynamics/thrust_availability.hpp"

using namespace roeopt;

namespace {

// 2027-03-20T12:00:00Z as a Julian date (2027-03-20 00:00 is JD 2461119.5): near the
// equinox, the Sun near the equator.
constexpr double epoch_2027_03_20_12h = 2461120.0;

chief_orbit circular_chief(double altitude_m, double inclination_deg, double raan_deg) {
  chief_orbit c = chief_orbit::from_semi_major_axis(constants::earth_radius_m + altitude_m, 0.0);
  c.inclination_rad = inclination_deg * constants::deg;
  c.raan_rad = raan_deg * constants::deg;
  return c;
}

double angle_deg(const vec3& a, const vec3& b) { return std::atan2(a.cross(b).norm(), a.dot(b)) / constants::deg; }

}  // namespace

TEST_CASE("the Sun against Vallado's example 5-1", "[unit][eclipse]") {
  // Vallado, Fundamentals of Astrodynamics and Applications, ex. 5-1: 2006-04-02 00:00
  // UTC (JD 2453827.5), r = (146186235, 28789144, 12481136) km, of date. The series is
  // stated to ~0.01 deg; the issue asks for 0.02 deg in direction. Measured: 0.0149 deg.
  const vec3 published(146186235e3, 28789144e3, 12481136e3);
  const vec3 r = sun_position_mean_of_date_m(2453827.5);
  CHECK(angle_deg(r, published) < 0.02);
  // The distance within the series' 1e-4 (M&G: a few 1e-5 of 1 au); measured 6e-7.
  CHECK(std::abs(r.norm() / published.norm() - 1) < 1e-4);
  // EME2000 differs from the mean of date by the precession since J2000 (0.087 deg in
  // 2006.25, T = 0.0625 century): what a frame mix-up would show.
  const double precession_deg = 1.3972 * (2453827.5 - julian_date_j2000) / 36525.0;
  CHECK(angle_deg(sun_position_eme2000_m(2453827.5), r) ==
        Approx(precession_deg * std::cos(23.44 * constants::deg)).epsilon(0.1));
}

TEST_CASE("lit fraction: 1 in sun, 0 in umbra, monotone through the penumbra", "[unit][eclipse]") {
  const vec3 sun(1.496e11, 0, 0);
  const double r = 7121e3;
  CHECK(lit_fraction(eclipse_model::conical, vec3(r, 0, 0), sun) == 1.0);
  CHECK(lit_fraction(eclipse_model::conical, vec3(-r, 0, 0), sun) == 0.0);
  CHECK(lit_fraction(eclipse_model::cylindrical, vec3(-r, 0, 0), sun) == 0.0);
  CHECK(lit_fraction(eclipse_model::none, vec3(-r, 0, 0), sun) == 1.0);
  // Along a circle in the Sun's plane from the anti-Sun point outwards: 0 ... 1, monotone.
  double previous = 0;
  int partial = 0;
  for (int k = 0; k <= 2000; ++k) {
    const double angle = constants::pi - 1.3 + 1.3 * k / 2000.0;  // from sunlight to the anti-Sun point
    const double nu = lit_fraction(eclipse_model::conical, vec3(r * std::cos(angle), r * std::sin(angle), 0), sun);
    if (k > 0) CHECK(nu <= previous + 1e-12);
    if (nu > 0 && nu < 1) ++partial;
    previous = nu;
  }
  CHECK(partial > 0);
  CHECK(previous == 0.0);
}

TEST_CASE("eclipse fraction of a circular orbit against the closed form", "[numeric][eclipse]") {
  // f = (1/pi) acos(sqrt(h^2 + 2 R_E h) / ((R_E + h) cos beta)) for the cylindrical shadow
  // of a circular orbit whose plane keeps beta (the Sun's elevation over it) fixed. Over a
  // 2-revolution Keplerian transfer beta moves with the Sun (0.04 deg a revolution at
  // most), so beta is measured at the middle of each eclipse; f is compared per revolution
  // of a fixed-Sun-direction stand-in: the eclipses' total over the transfer divided by tf
  // against f at the transfer's mean beta, to 1e-4 (the tolerance; beta's drift
  // moves f by ~1e-5 over 3 h).
  const double re = constants::earth_radius_m;
  for (const double h : {400e3, 750e3}) {
    for (const double raan : {0.0, 30.0, 60.0}) {
      const chief_orbit chief = circular_chief(h, 98.0, raan);
      const chief_ephemeris eph(chief, planner_model_kind::keplerian, epoch_2027_03_20_12h);
      const double period = constants::two_pi / chief.mean_motion_rad_s;
      const double tf = 4 * period;
      const eclipse_timeline t = chief_eclipses(eclipse_model::cylindrical, eph, tf);
      // beta at mid-transfer: the Sun's angle above the orbit plane.
      const vec3 normal = eph.position_m(0).cross(eph.position_m(0.25 * period)).normalized();
      const vec3 s = eph.sun_position_m(0.5 * tf).normalized();
      const double beta = std::asin(normal.dot(s));
      const double arg = std::sqrt(h * h + 2 * re * h) / ((re + h) * std::cos(beta));
      const double expected = arg >= 1 ? 0.0 : std::acos(arg) / constants::pi;
      INFO("h " << h << " raan " << raan << " beta " << beta / constants::deg);
      CHECK(t.shadow_fraction == Approx(expected).margin(1e-4));
      if (expected > 0) CHECK(t.intervals_s.size() >= 3);
    }
  }
}

TEST_CASE("shadow edges against a plain bisection of the shadow function", "[numeric][eclipse]") {
  chief_orbit chief = circular_chief(743e3, 98.0, 20.0);
  chief.eccentricity = 0.001;
  const chief_ephemeris eph(chief, planner_model_kind::j2, epoch_2027_03_20_12h);
  const double tf = 2 * constants::two_pi / chief.mean_motion_rad_s;
  const eclipse_timeline t = chief_eclipses(eclipse_model::conical, eph, tf);
  REQUIRE(t.intervals_s.size() == 2);
  REQUIRE(t.umbra_s.size() == 2);
  const auto bisect = [&](const std::function<double(double)>& g, double lo, double hi) {
    const bool lo_negative = g(lo) < 0;
    for (int k = 0; k < 60; ++k) {
      const double mid = 0.5 * (lo + hi);
      if ((g(mid) < 0) == lo_negative)
        lo = mid;
      else
        hi = mid;
    }
    return 0.5 * (lo + hi);
  };
  const auto penumbra = [&](double s) { return penumbra_function(eph.position_m(s), eph.sun_position_m(s)); };
  const auto umbra = [&](double s) { return umbra_function(eph.position_m(s), eph.sun_position_m(s)); };
  for (std::size_t i = 0; i < 2; ++i) {
    // Brackets from a 1-s scan about each edge; the edges agree to 1 ms (the contract).
    const auto edge = [&](const std::function<double(double)>& g, double t_edge) {
      return bisect(g, t_edge - 1.0, t_edge + 1.0);
    };
    CHECK(std::abs(edge(penumbra, t.intervals_s[i][0]) - t.intervals_s[i][0]) < 1e-3);
    CHECK(std::abs(edge(penumbra, t.intervals_s[i][1]) - t.intervals_s[i][1]) < 1e-3);
    CHECK(std::abs(edge(umbra, t.umbra_s[i][0]) - t.umbra_s[i][0]) < 1e-3);
    CHECK(std::abs(edge(umbra, t.umbra_s[i][1]) - t.umbra_s[i][1]) < 1e-3);
    // A LEO penumbra lasts 8-20 s (next-wave.md sec. 2: 8-11 s at beta ~ 0).
    CHECK(t.umbra_s[i][0] - t.intervals_s[i][0] > 5.0);
    CHECK(t.umbra_s[i][0] - t.intervals_s[i][0] < 30.0);
  }
  // nu: 1 before, 0 inside, the lit fraction (within the fit's 1e-6) in the penumbra.
  const double t_in = t.intervals_s[0][0], t_umbra = t.umbra_s[0][0];
  CHECK(t.availability.at(t_in - 1) == 1.0);
  CHECK(t.availability.at(0.5 * (t.umbra_s[0][0] + t.umbra_s[0][1])) == 0.0);
  for (int k = 1; k < 20; ++k) {
    const double s = t_in + (t_umbra - t_in) * k / 20.0;
    CHECK(std::abs(t.availability.at(s) -
                   lit_fraction(eclipse_model::conical, eph.position_m(s), eph.sun_position_m(s))) <
          2 * thrust_availability::fit_tolerance);
  }
}

TEST_CASE("the interpolated Sun against the series, and a coarse interpolation seen", "[unit][eclipse]") {
  // Two days from the epoch, 20001 samples. The series itself is rounded in time: its
  // Julian date's ulp (4.7e-10 d = 4e-5 s) is 1.3 m of the Sun's motion (3.2e4 m/s), so
  // a difference of up to 2 m is the series' own noise, not the interpolation's.
  constexpr double series_rounding_m = 2.0;
  const double duration_s = 2 * 86400.0;
  const auto largest_difference = [&](double piece_s) {
    const sun_track track(epoch_2027_03_20_12h, duration_s, piece_s);
    double worst = 0;
    for (int k = 0; k <= 20000; ++k) {
      const double t = duration_s * k / 20000.0;
      worst =
          std::max(worst, (track.position_m(t) - sun_position_eme2000_m(epoch_2027_03_20_12h + t / 86400.0)).norm());
    }
    return worst;
  };
  // The shadow search's 600-s pieces: the bound is 3e-3 m.
  CHECK(sun_track::interpolation_error_bound_m(sun_track::default_piece_s) < 4e-3);
  CHECK(largest_difference(sun_track::default_piece_s) <
        sun_track::interpolation_error_bound_m(sun_track::default_piece_s) + series_rounding_m);
  // Six-hour and one-day pieces: an error the test sees (above 10 m), within its bound
  // (140 m and 8.7 km), so the bound holds where the interpolation is visible.
  for (double coarse_s : {6 * 3600.0, 86400.0}) {
    const double seen = largest_difference(coarse_s);
    INFO("piece " << coarse_s << " s: seen " << seen << " m, bound " << sun_track::interpolation_error_bound_m(coarse_s)
                  << " m");
    CHECK(seen > 10.0);
    CHECK(seen < sun_track::interpolation_error_bound_m(coarse_s) + series_rounding_m);
  }
}

TEST_CASE("nu follows the exact lit fraction densely on every penumbra piece", "[numeric][eclipse]") {
  // Against the exact series Sun and the chief's exact position, 64 points on every
  // partial piece of two revolutions at three RAANs (the Sun interpolated and the pieces
  // graded toward the edges in the timeline). The fit is checked at 9 points a piece
  // only, and between them the (t - t_edge)^(3/2) onset is not met to fit_tolerance:
  // densely the error is up to 3.4e-5 with the exact Sun and bisection (the previous
  // fit), 5.7e-5 now (RAAN 20). Measured, not proven: the bound here is 1e-4 (the
  // fit_tolerance the certificate assumes, 2e-6, is NOT met densely: an open gap, not
  // a tolerance of this test).
  for (double raan_deg : {0.0, 20.0, 60.0}) {
    const chief_orbit chief = circular_chief(743e3, 98.0, raan_deg);
    const chief_ephemeris eph(chief, planner_model_kind::j2, epoch_2027_03_20_12h);
    const double tf = 2 * constants::two_pi / chief.mean_motion_rad_s;
    const eclipse_timeline t = chief_eclipses(eclipse_model::conical, eph, tf);
    REQUIRE_FALSE(t.intervals_s.empty());
    double worst = 0;
    int partial = 0;
    for (const auto& p : t.availability.pieces()) {
      if (p.kind != thrust_availability::level::partial) continue;
      ++partial;
      for (int k = 0; k <= 64; ++k) {
        const double s = p.t0_s + (p.t1_s - p.t0_s) * k / 64.0;
        worst = std::max(worst, std::abs(p.value(s) - lit_fraction(eclipse_model::conical, eph.position_m(s),
                                                                   eph.sun_position_m(s))));
      }
    }
    INFO("RAAN " << raan_deg << ": " << partial << " partial pieces, largest error " << worst);
    CHECK(partial > 0);
    CHECK(worst < 1e-4);
  }
}

TEST_CASE("the chief's radial speed bound holds, and the shadow's edges do not depend on it", "[unit][eclipse]") {
  // The bound a e |M'| / sqrt(1 - e^2) on d|r|/dt (central differences of |r| along the
  // orbit, 2000 samples: within the bound, and within 1 % of it, its largest value), and
  // the root search with it gives the same edges, to the bit, as with the plain speed (a
  // looser bound bisects further before its proofs, down to the same leaves).
  for (const double e : {0.0, 0.001, 0.02}) {
    for (const double raan_deg : {0.0, 30.0, 75.0}) {
      chief_orbit chief = chief_orbit::from_semi_major_axis(7121e3, 0.0);
      chief.eccentricity = e;
      chief.inclination_rad = 98.0 * constants::deg;
      chief.raan_rad = raan_deg * constants::deg;
      chief.arg_perigee_rad = 0.3;
      const chief_ephemeris eph(chief, planner_model_kind::j2, epoch_2027_03_20_12h);
      const double period = constants::two_pi / chief.mean_motion_rad_s;
      const double tf = 2 * period, h = 1e-2;
      double largest = 0;
      for (int k = 0; k < 2000; ++k) {
        const double t = tf * (k + 0.5) / 2000;
        largest = std::max(largest, std::abs(eph.position_m(t + h).norm() - eph.position_m(t - h).norm()) / (2 * h));
      }
      INFO("e " << e << " RAAN " << raan_deg << ": largest d|r|/dt " << largest << ", bound "
                << eph.radial_speed_bound_mps());
      // 1e-6 m/s: the central difference's rounding (|r| ~ 7e6 m to 1e-9 m, over 2 h).
      CHECK(largest <= eph.radial_speed_bound_mps() + 1e-6);
      if (e > 0) CHECK(largest >= 0.99 * eph.radial_speed_bound_mps());
      path_bounds tight{eph.speed_bound_mps(), eph.min_radius_m(), eph.max_radius_m(), eph.direction_rate_bound(),
                        eph.radial_speed_bound_mps()};
      path_bounds plain = tight;
      plain.radial_speed_mps = -1;  // the speed, as for any path
      const auto position = [&eph](double t) { return eph.position_m(t); };
      const eclipse_timeline a = eclipses_along(eclipse_model::conical, position, tight, epoch_2027_03_20_12h, tf);
      const eclipse_timeline b = eclipses_along(eclipse_model::conical, position, plain, epoch_2027_03_20_12h, tf);
      CHECK(a.intervals_s == b.intervals_s);
      CHECK(a.umbra_s == b.umbra_s);
      CHECK(a.availability.edges_s() == b.availability.edges_s());
      CHECK(a.shadow_fraction == b.shadow_fraction);
      if (raan_deg == 0.0) CHECK(a.intervals_s.size() >= 2);
    }
  }
}

TEST_CASE("shadow_roots_pair finds each function's roots as shadow_roots does alone", "[unit][eclipse]") {
  // Two functions whose searches part early (different roots) and late (the penumbra's
  // and the umbra's functions, a few seconds apart): the same roots, to the bit.
  const auto f = [](double t) { return std::sin(t) - 0.999; };
  const auto g = [](double t) { return 0.5 * std::cos(3 * t) - 0.2; };  // |g'| <= 1.5
  const auto both = shadow_roots_pair([&](double t) { return std::array<double, 2>{f(t), g(t)}; }, 1.5, 0.0, 20.0);
  CHECK(both[0] == shadow_roots(f, 1.5, 0.0, 20.0));
  CHECK(both[1] == shadow_roots(g, 1.5, 0.0, 20.0));
  CHECK(both[0].size() == 6);
  CHECK(both[1].size() == 19);  // cos(3t) = 0.4 twice a period 2 pi / 3: 9.55 periods on [0, 20]
  for (double raan_deg : {0.0, 40.0}) {
    const chief_orbit chief = circular_chief(743e3, 98.0, raan_deg);
    const chief_ephemeris eph(chief, planner_model_kind::j2, epoch_2027_03_20_12h);
    const double tf = 2 * constants::two_pi / chief.mean_motion_rad_s;
    const auto penumbra = [&](double t) { return penumbra_function(eph.position_m(t), eph.sun_position_m(t)); };
    const auto umbra = [&](double t) { return umbra_function(eph.position_m(t), eph.sun_position_m(t)); };
    const double rate = 4e-3;  // above the conical bound at this orbit (~1.1e-3 rad/s)
    const auto pair = shadow_roots_pair(
        [&](double t) {
          return std::array<double, 2>{penumbra(t), umbra(t)};
        },
        rate, 0.0, tf);
    INFO("RAAN " << raan_deg);
    CHECK(pair[0] == shadow_roots(penumbra, rate, 0.0, tf));
    CHECK(pair[1] == shadow_roots(umbra, rate, 0.0, tf));
    CHECK(pair[0].size() == 4);
    CHECK(pair[1].size() == 4);
  }
}

TEST_CASE("shadow_roots finds every sign change of a function with a known rate bound", "[unit][eclipse]") {
  // sin(t) - 0.999 has roots 2 pi k + asin(0.999) and pi - asin(0.999) + 2 pi k: short
  // positive spans (0.09 s) that a 1-s grid would miss; |g'| <= 1.
  const auto g = [](double t) { return std::sin(t) - 0.999; };
  const auto roots = shadow_roots(g, 1.0, 0.0, 20.0);
  REQUIRE(roots.size() == 6);
  const double first = std::asin(0.999);
  CHECK(roots[0] == Approx(first).margin(1e-4));
  CHECK(roots[1] == Approx(constants::pi - first).margin(1e-4));
  CHECK(roots[5] == Approx(4 * constants::pi + constants::pi - first).margin(1e-4));
}

TEST_CASE("thrust availability: pieces, integral, combination", "[unit][eclipse]") {
  using level = thrust_availability::level;
  const thrust_availability full(100.0);
  CHECK(full.always_full());
  CHECK(full.edges_s().empty());
  CHECK(full.integral(10, 30) == 20.0);

  // A ramp 1 -> 0 on [20, 30] (partial), none on [30, 50], full elsewhere.
  std::vector<thrust_availability::piece> pieces = {{0, 20, level::full, {}}};
  for (const auto& p : thrust_availability::fit_partial([](double t) { return (30 - t) / 10; }, 20, 30))
    pieces.push_back(p);
  pieces.push_back({30, 50, level::none, {}});
  pieces.push_back({50, 100, level::full, {}});
  const thrust_availability a(100.0, pieces);
  CHECK_FALSE(a.always_full());
  CHECK(a.edges_s() == std::vector<double>{20, 30, 50});
  CHECK(a.at(25) == Approx(0.5).margin(1e-12));
  CHECK(a.at(40) == 0.0);
  CHECK(a.at(60) == 1.0);
  CHECK(a.integral(0, 100) == Approx(20 + 5 + 50).epsilon(1e-14));
  CHECK(a.integral(25, 35) == Approx(1.25).epsilon(1e-14));
  CHECK(a.clip({{10, 60}}) == std::vector<std::array<double, 2>>{{10, 30}, {50, 60}});

  // The runs of partial pieces: the ramp is one, however many pieces its fit took; a
  // second ramp after a none piece is another.
  CHECK(full.partial_runs().empty());
  const auto runs = a.partial_runs();
  REQUIRE(runs.size() == 1);
  CHECK(a.pieces()[runs[0][0]].t0_s == 20.0);
  CHECK(a.pieces()[runs[0][1]].t1_s == 30.0);
  auto two_ramps = pieces;
  two_ramps.pop_back();
  for (const auto& p : thrust_availability::fit_partial([](double t) { return (t - 50) / 10; }, 50, 60))
    two_ramps.push_back(p);
  two_ramps.push_back({60, 100, level::full, {}});
  const thrust_availability b(100.0, two_ramps);
  const auto both_runs = b.partial_runs();
  REQUIRE(both_runs.size() == 2);
  CHECK(b.pieces()[both_runs[0][1]].t1_s == 30.0);
  CHECK(b.pieces()[both_runs[1][0]].t0_s == 50.0);
  CHECK(b.pieces()[both_runs[1][1]].t1_s == 60.0);
  for (const auto& [first, last] : both_runs)
    for (std::size_t i = first; i <= last; ++i) CHECK(b.pieces()[i].kind == level::partial);

  // An operations window: no thrust on [70, 80]. The product keeps both restrictions.
  const thrust_availability window(100.0,
                                   {{0, 70, level::full, {}}, {70, 80, level::none, {}}, {80, 100, level::full, {}}});
  const thrust_availability both = a.combined(window);
  CHECK(both.at(25) == Approx(0.5).margin(1e-12));
  CHECK(both.at(75) == 0.0);
  CHECK(both.integral(0, 100) == Approx(75 - 10).epsilon(1e-14));
  CHECK(both.unavailable_intervals() == std::vector<std::array<double, 2>>{{30, 50}, {70, 80}});
  CHECK_THROWS_AS(thrust_availability(100.0, {{0, 50, level::full, {}}}), std::invalid_argument);
}

TEST_CASE("thrust availability: a partial piece's series range bounds the series between the fit's checks",
          "[unit][eclipse]") {
  // The penumbrae of a two-revolution SSO transfer at three RAANs: on every partial piece
  // and on cuts of it, the Bernstein range must hold the series at 257 points (an error in
  // the conversion moves the coefficients by O(1) of the series and is seen), and be tight
  // where the series is nearly linear (a cut of a tenth of a piece: within 1e-3 of the
  // sampled extremes, the curvature's share over so short a cut).
  int pieces = 0;
  double widest_slack = 0;
  for (double raan_deg : {0.0, 20.0, 60.0}) {
    const chief_orbit chief = circular_chief(743e3, 98.0, raan_deg);
    const chief_ephemeris eph(chief, planner_model_kind::j2, epoch_2027_03_20_12h);
    const double tf = 2 * constants::two_pi / chief.mean_motion_rad_s;
    const eclipse_timeline t = chief_eclipses(eclipse_model::conical, eph, tf);
    for (const auto& p : t.availability.pieces()) {
      if (p.kind != thrust_availability::level::partial) continue;
      ++pieces;
      const double w = p.t1_s - p.t0_s;
      for (const auto& [a, b] : {std::array<double, 2>{p.t0_s, p.t1_s}, {p.t0_s + 0.3 * w, p.t0_s + 0.4 * w}}) {
        const auto range = p.series_range(a, b);
        double lo = INFINITY, hi = -INFINITY;
        for (int k = 0; k <= 256; ++k) {
          const double x = 2 * (a + (b - a) * k / 256.0 - p.t0_s) / w - 1;
          double v = 0, p_prev = 1, p_cur = x;
          v = p.legendre[0] + p.legendre[1] * x;
          for (std::size_t j = 1; j + 1 < 8; ++j) {
            const double jd = static_cast<double>(j);
            const double next = ((2 * jd + 1) * x * p_cur - jd * p_prev) / (jd + 1);
            v += p.legendre[j + 1] * next;
            p_prev = p_cur;
            p_cur = next;
          }
          lo = std::min(lo, v);
          hi = std::max(hi, v);
        }
        INFO("RAAN " << raan_deg << " piece [" << p.t0_s << ", " << p.t1_s << "] on [" << a << ", " << b << "]");
        CHECK(range[0] <= lo);
        CHECK(range[1] >= hi);
        if (b - a < 0.5 * w) {
          CHECK(range[1] - hi < 1e-3);
          CHECK(lo - range[0] < 1e-3);
          widest_slack = std::max({widest_slack, range[1] - hi, lo - range[0]});
        }
      }
    }
  }
  INFO("largest slack on a tenth of a piece: " << widest_slack);
  CHECK(pieces > 0);
  // Full and none pieces: their constants.
  const thrust_availability::piece full{0, 1, thrust_availability::level::full, {}};
  const thrust_availability::piece none{0, 1, thrust_availability::level::none, {}};
  CHECK(full.series_range(0.2, 0.4) == std::array<double, 2>{1.0, 1.0});
  CHECK(none.series_range(0.2, 0.4) == std::array<double, 2>{0.0, 0.0});
}

TEST_CASE("thrust availability: the hinted piece lookup equals the plain one", "[unit][eclipse]") {
  // piece_index(t, hint) and at(t, hint), which a propagation's right-hand side calls with
  // the piece of its previous call, against piece_index(t) and at(t): on every piece of the
  // shadow timelines of two SSO transfers (penumbrae of graded partial pieces) and of a
  // hand-made profile, at each piece's ends and one ulp either side of them (where "the
  // later piece at an edge" is decided), inside, before 0, after tf and at NaN; with every
  // hint near the piece, at the ends of the list and beyond it; and walking through time
  // forward and backward with the hint carried from call to call.
  using level = thrust_availability::level;
  std::vector<thrust_availability> cases;
  for (double raan_deg : {0.0, 20.0}) {
    const chief_orbit chief = circular_chief(743e3, 98.0, raan_deg);
    const chief_ephemeris eph(chief, planner_model_kind::j2, epoch_2027_03_20_12h);
    cases.push_back(
        chief_eclipses(eclipse_model::conical, eph, 2 * constants::two_pi / chief.mean_motion_rad_s).availability);
  }
  std::vector<thrust_availability::piece> ramp = {{0, 20, level::full, {}}};
  for (const auto& p : thrust_availability::fit_partial([](double t) { return (30 - t) / 10; }, 20, 30))
    ramp.push_back(p);
  ramp.push_back({30, 50, level::none, {}});
  ramp.push_back({50, 100, level::full, {}});
  cases.emplace_back(100.0, ramp);
  cases.emplace_back(100.0);  // a single piece
  int compared = 0;
  for (const thrust_availability& nu : cases) {
    const auto& pieces = nu.pieces();
    const std::size_t count = pieces.size();
    const double tf = nu.duration_s();
    std::vector<double> times = {-1.0, 0.0, tf, tf + 1.0, NAN};
    for (const auto& p : pieces)
      for (double t : {p.t0_s, p.t1_s})
        times.insert(times.end(), {t, std::nextafter(t, -INFINITY), std::nextafter(t, INFINITY)});
    for (const auto& p : pieces) times.push_back(0.5 * (p.t0_s + p.t1_s));
    for (double t : times) {
      const std::size_t plain = nu.piece_index(t);
      const double clamped = std::clamp(t, 0.0, tf);
      const double plain_value = nu.at(t);
      std::vector<std::size_t> hints = {0, count - 1, count, count + 7};
      for (std::size_t d = 0; d < 3; ++d) {
        hints.push_back(plain + d);
        if (plain >= d) hints.push_back(plain - d);
      }
      for (std::size_t hint : hints) {
        INFO("t = " << t << ", hint " << hint << " of " << count << " pieces; plain " << plain);
        CHECK(nu.piece_index(t, hint) == plain);
        std::size_t carried = hint;
        const double v = nu.at(t, carried);
        if (std::isnan(t)) continue;  // at() of NaN is not defined
        CHECK(v == plain_value);
        CHECK(carried == nu.piece_index(clamped));
        ++compared;
      }
    }
    // Walks through [0, tf] and beyond, forward and backward, the hint carried along.
    for (const int direction : {1, -1}) {
      std::size_t hint = direction > 0 ? 0 : count - 1;
      const int steps = 4000;
      for (int k = 0; k <= steps; ++k) {
        const int j = direction > 0 ? k : steps - k;
        const double t = -0.01 * tf + 1.02 * tf * j / steps;
        const double v = nu.at(t, hint);
        INFO("walk " << direction << ", t = " << t);
        CHECK(v == nu.at(t));
        CHECK(hint == nu.piece_index(std::clamp(t, 0.0, tf)));
        ++compared;
      }
    }
  }
  INFO(compared << " lookups compared");
  CHECK(compared > 1000);
  CHECK(cases[0].pieces().size() > 20);  // the timeline has penumbrae of several pieces
}
