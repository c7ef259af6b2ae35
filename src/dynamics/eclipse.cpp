#include "dynamics/eclipse.hpp"

#include <algorithm>
#include <boost/math/tools/roots.hpp>
#include <cmath>

#include "core/constants.hpp"
#include "core/enum_names.hpp"
#include "dynamics/j2_mean_model.hpp"
#include "dynamics/orbital_elements.hpp"
#include "dynamics/sun_ephemeris.hpp"

namespace roeopt {
namespace {

constexpr auto eclipse_model_names =
    make_enum_names(std::pair{eclipse_model::none, "none"}, std::pair{eclipse_model::cylindrical, "cylindrical"},
                    std::pair{eclipse_model::conical, "conical"});

// Bounds on the Sun's apparent motion in the M&G series (sun_ephemeris.cpp): its
// longitude moves at dM/dt (1 + 6892" cos M + 2 * 72" cos 2M) <= 1.9910e-7 * 1.0341 rad/s,
// so the direction s^ turns at most 2.1e-7 rad/s; its speed is at most
// r dlambda/dt + |dr/dt| <= 1.5212e11 * 2.06e-7 + 2.5e9 * 2.0e-7 < 3.2e4 m/s.
constexpr double sun_direction_rate_bound = 2.1e-7;  // [rad/s]
constexpr double sun_speed_bound = 3.2e4;            // [m/s]
constexpr double sun_min_distance_m = 1.46e11;       // perihelion 1.471e11 m, less the series' error
// The 1-ms leaves of the root bracketing, and TOMS 748's stop on the bracket's width.
constexpr double leaf_s = 1e-3;
constexpr double root_tolerance_s = 1e-4;

struct disc_angles {
  double sun, earth, separation;  // a, b, c [rad]
};
disc_angles angles(const vec3& r, const vec3& r_sun) {
  const vec3 to_sun = r_sun - r;
  const double d = to_sun.norm(), rn = r.norm();
  const double cos_c = std::clamp(-r.dot(to_sun) / (rn * d), -1.0, 1.0);
  return {std::asin(sun_radius_m / d), std::asin(std::min(1.0, constants::earth_radius_m / rn)), std::acos(cos_c)};
}

constexpr auto shadow_body_names =
    make_enum_names(std::pair{shadow_body::chief, "chief"}, std::pair{shadow_body::deputy, "deputy"});

}  // namespace

const char* to_string(eclipse_model model) { return eclipse_model_names.name(model); }
std::optional<eclipse_model> eclipse_model_from_string(const std::string& text) {
  return eclipse_model_names.parse(text);
}
const char* to_string(shadow_body body) { return shadow_body_names.name(body); }
std::optional<shadow_body> shadow_body_from_string(const std::string& text) { return shadow_body_names.parse(text); }

double cylindrical_shadow_function(const vec3& r_m, const vec3& r_sun_m) {
  const vec3 s = r_sun_m.normalized();
  const double along = r_m.dot(s);
  if (along >= 0) return r_m.norm() - constants::earth_radius_m;
  return (r_m - along * s).norm() - constants::earth_radius_m;  // continuous: |r_perp| = |r| at r . s^ = 0
}

double penumbra_function(const vec3& r_m, const vec3& r_sun_m) {
  const disc_angles g = angles(r_m, r_sun_m);
  return g.separation - (g.sun + g.earth);
}

double umbra_function(const vec3& r_m, const vec3& r_sun_m) {
  const disc_angles g = angles(r_m, r_sun_m);
  return g.separation - (g.earth - g.sun);
}

double lit_fraction(eclipse_model model, const vec3& r_m, const vec3& r_sun_m) {
  switch (model) {
    case eclipse_model::none: return 1.0;
    case eclipse_model::cylindrical: return cylindrical_shadow_function(r_m, r_sun_m) < 0 ? 0.0 : 1.0;
    case eclipse_model::conical: break;
  }
  const disc_angles g = angles(r_m, r_sun_m);
  const double a = g.sun, b = g.earth, c = g.separation;
  if (c >= a + b) return 1.0;
  if (c < b - a) return 0.0;
  if (c < a - b) return 1.0 - (b * b) / (a * a);  // annular (the Earth smaller than the Sun): never in LEO
  // M&G eq. 3.87: the overlap of two discs of radii a and b with centres c apart.
  const double x = (c * c + a * a - b * b) / (2 * c);
  const double y = std::sqrt(std::max(0.0, a * a - x * x));
  const double area =
      a * a * std::acos(std::clamp(x / a, -1.0, 1.0)) + b * b * std::acos(std::clamp((c - x) / b, -1.0, 1.0)) - c * y;
  return std::clamp(1.0 - area / (constants::pi * a * a), 0.0, 1.0);
}

chief_ephemeris::chief_ephemeris(const chief_orbit& chief, planner_model_kind model, double epoch_julian_date)
    : m_chief(chief), m_epoch_jd(epoch_julian_date) {
  const double n = chief.mean_motion_rad_s, e = chief.eccentricity, a = chief.semi_major_axis_m;
  m_anomaly_rate = n;
  if (model == planner_model_kind::j2) {
    const j2_secular_terms terms = j2_secular_terms::of(a, e, chief.inclination_rad);
    // model.md sec. 10: theta advances at n + kappa (eta P + Q), of which the perigee's
    // kappa Q, the node at -2 kappa cos i.
    m_raan_rate = -2.0 * terms.kappa * std::cos(chief.inclination_rad);
    m_perigee_rate = terms.kappa * terms.q;
    m_anomaly_rate = n + terms.kappa * terms.eta * terms.p;
  }
  const double frame_rate = std::abs(m_raan_rate) + std::abs(m_perigee_rate);
  m_min_radius = a * (1 - e);
  m_max_radius = a * (1 + e);
  // |dr/dt| <= (|RAAN'| + |omega'|) r_max + |M'| a sqrt((1 + e) / (1 - e)) (the
  // perifocal speed is at most the perigee's, n a sqrt((1 + e)/(1 - e)), per unit n).
  m_speed_bound = frame_rate * a * (1 + e) + std::abs(m_anomaly_rate) * a * std::sqrt((1 + e) / (1 - e));
  // r^ turns at most at the frame's rate plus the true anomaly's, whose largest value is
  // M' (1 + e)^2 / (1 - e^2)^(3/2) at perigee.
  m_direction_rate_bound = frame_rate + std::abs(m_anomaly_rate) * (1 + e) * (1 + e) / std::pow(1 - e * e, 1.5);
  // |r| = a (1 - e cos E), so d|r|/dt = a e sin E M' / (1 - e cos E), whose largest
  // |sin E| / (1 - e cos E) is 1 / sqrt(1 - e^2) (at cos E = e); the plane's and the
  // perigee's drift rotate r without changing |r|.
  m_radial_speed_bound = a * e * std::abs(m_anomaly_rate) / std::sqrt((1 - e) * (1 + e));
  m_eta = std::sqrt((1.0 - e) * (1.0 + e));
  m_fixed_rotation = perifocal_to_eci(chief.raan_rad, chief.inclination_rad, chief.arg_perigee_rad);
  // The elements' domain, as to_cartesian checks it (the decoder has refused worse).
  to_cartesian({a, e, chief.inclination_rad, chief.raan_rad, chief.arg_perigee_rad, 0.0});
}

Eigen::Matrix3d chief_ephemeris::perifocal_to_eci(double raan_rad, double inclination_rad, double arg_perigee_rad) {
  return (Eigen::AngleAxisd(raan_rad, vec3::UnitZ()) * Eigen::AngleAxisd(inclination_rad, vec3::UnitX()) *
          Eigen::AngleAxisd(arg_perigee_rad, vec3::UnitZ()))
      .toRotationMatrix();
}

// to_cartesian's position of the elements at t (Schaub and Junkins sec. 9.6), without
// the velocity, and with the rotation formed once when the plane and perigee are fixed.
vec3 chief_ephemeris::position_m(double t_s) const {
  const double a = m_chief.semi_major_axis_m, e = m_chief.eccentricity;
  const double big_e = eccentric_anomaly(m_chief.theta0_rad - m_chief.arg_perigee_rad + m_anomaly_rate * t_s, e);
  const vec3 pos_pf{a * (std::cos(big_e) - e), a * m_eta * std::sin(big_e), 0.0};
  if (m_raan_rate == 0 && m_perigee_rate == 0) return m_fixed_rotation * pos_pf;
  return perifocal_to_eci(m_chief.raan_rad + m_raan_rate * t_s, m_chief.inclination_rad,
                          m_chief.arg_perigee_rad + m_perigee_rate * t_s) *
         pos_pf;
}

vec3 chief_ephemeris::sun_position_m(double t_s) const { return sun_position_eme2000_m(m_epoch_jd + t_s / 86400.0); }

std::vector<double> shadow_roots(const std::function<double(double)>& g, double rate_bound, double t0_s, double t1_s) {
  std::vector<double> roots;
  struct span {
    double a, ga, b, gb;
  };
  std::vector<span> stack = {{t0_s, g(t0_s), t1_s, g(t1_s)}};
  while (!stack.empty()) {
    const span s = stack.back();
    stack.pop_back();
    const double h = s.b - s.a;
    const bool same_sign = (s.ga < 0) == (s.gb < 0);
    if (same_sign && std::abs(s.ga) + std::abs(s.gb) > rate_bound * h) continue;  // proven: no root
    if (h <= leaf_s) {
      if (same_sign) continue;  // a dip shorter than a leaf (never seen: an edge crossing lasts seconds)
      std::uintmax_t iterations = 100;
      const auto width = [](double lo, double hi) { return hi - lo < root_tolerance_s; };
      const auto r = boost::math::tools::toms748_solve(g, s.a, s.b, s.ga, s.gb, width, iterations);
      roots.push_back(0.5 * (r.first + r.second));
      continue;
    }
    const double m = 0.5 * (s.a + s.b), gm = g(m);
    stack.push_back({m, gm, s.b, s.gb});  // the later half last: popped after the earlier
    stack.push_back({s.a, s.ga, m, gm});
  }
  return roots;
}

std::array<std::vector<double>, 2> shadow_roots_pair(const std::function<std::array<double, 2>(double)>& g,
                                                     double rate_bound, double t0_s, double t1_s) {
  std::array<std::vector<double>, 2> roots;
  struct span {
    double a, b;
    std::array<double, 2> ga, gb;
    std::array<bool, 2> open;  // the function still to be searched on this span
  };
  std::vector<span> stack = {{t0_s, t1_s, g(t0_s), g(t1_s), {true, true}}};
  while (!stack.empty()) {
    span s = stack.back();
    stack.pop_back();
    const double h = s.b - s.a;
    bool bisect = false;
    // Each function's step is shadow_roots' on the same span.
    for (std::size_t k = 0; k < 2; ++k) {
      if (!s.open[k]) continue;
      const bool same_sign = (s.ga[k] < 0) == (s.gb[k] < 0);
      if (same_sign && std::abs(s.ga[k]) + std::abs(s.gb[k]) > rate_bound * h) {
        s.open[k] = false;  // proven: no root
        continue;
      }
      if (h <= leaf_s) {
        s.open[k] = false;
        if (same_sign) continue;
        std::uintmax_t iterations = 100;
        const auto width = [](double lo, double hi) { return hi - lo < root_tolerance_s; };
        const auto gk = [&g, k](double t) { return g(t)[k]; };
        const auto r = boost::math::tools::toms748_solve(gk, s.a, s.b, s.ga[k], s.gb[k], width, iterations);
        roots[k].push_back(0.5 * (r.first + r.second));
        continue;
      }
      bisect = true;
    }
    if (!bisect) continue;
    const double m = 0.5 * (s.a + s.b);
    const std::array<double, 2> gm = g(m);
    stack.push_back({m, s.b, gm, s.gb, s.open});  // the later half last: popped after the earlier
    stack.push_back({s.a, m, s.ga, gm, s.open});
  }
  return roots;
}

eclipse_timeline chief_eclipses(eclipse_model model, const chief_ephemeris& eph, double duration_s) {
  const path_bounds bounds{eph.speed_bound_mps(), eph.min_radius_m(), eph.max_radius_m(), eph.direction_rate_bound(),
                           eph.radial_speed_bound_mps()};
  return eclipses_along(
      model, [&eph](double t) { return eph.position_m(t); }, bounds, eph.epoch_julian_date(), duration_s);
}

eclipse_timeline eclipses_along(eclipse_model model, const std::function<vec3(double)>& position_m,
                                const path_bounds& bounds, double epoch_julian_date, double duration_s) {
  eclipse_timeline out;
  out.model = model;
  out.availability = thrust_availability(duration_s);
  if (model == eclipse_model::none) return out;
  const double v = bounds.speed_mps, r_min = bounds.min_radius_m;
  // The Sun interpolated (sun_track): its error, 3e-3 m, turns the angles a and c by
  // 2e-14 rad, which moves an edge by 2e-14 rad / |dc/dt| (2e-11 s at the orbit's 1e-3 rad/s) and nu
  // by 6e-12 (|dnu/dc| <= 2 / (pi a) = 139 / rad), against the 1e-4-s root tolerance
  // and the 1e-6 fit tolerance; the interpolant's speed differs from the series' by
  // ~1e-4 m/s, inside the margin of sun_speed_bound (the series' largest is 3.03e4 m/s).
  struct {
    const std::function<vec3(double)>& position;
    sun_track sun;
    vec3 position_m(double t) const { return position(t); }
    vec3 sun_position_m(double t) const { return sun.position_m(t); }
  } const eph{position_m, sun_track(epoch_julian_date, duration_s)};
  std::vector<double> events;
  if (model == eclipse_model::cylindrical) {
    // d|r_perp|/dt <= |v| + 2 |r| |ds^/dt|, and d(|r| - R_E)/dt <= |v|.
    const double rate = v + 2.0 * bounds.max_radius_m * sun_direction_rate_bound;
    events =
        shadow_roots([&](double t) { return cylindrical_shadow_function(eph.position_m(t), eph.sun_position_m(t)); },
                     rate, 0.0, duration_s);
  } else {
    // dc/dt <= |d(-r^)/dt| + |d(r_sun - r)^/dt| <= omega_r + (v + v_sun) / d_sun;
    // da/dt <= R_S (v + v_sun) / (d_sun^2 cos a); db/dt <= R_E |d|r|/dt| / (r sqrt(r^2 - R_E^2)),
    // with the radial speed where the path gives one (the chief: 7.5 m/s at e = 0.001,
    // where the speed is 7.5 km/s: the rate bound 3.2e-3 -> 1.1e-3 rad/s on case B, so
    // far fewer intervals to bisect before they are proven free of roots; the leaves that
    // hold a sign change are the same, so are the roots).
    const double re = constants::earth_radius_m;
    const double d_sun = sun_min_distance_m - 1e8;
    const double dr = bounds.radial_speed_mps >= 0 ? std::min(bounds.radial_speed_mps, v) : v;
    const double dc = bounds.direction_rate + (v + sun_speed_bound) / d_sun;
    const double da = sun_radius_m * (v + sun_speed_bound) / (d_sun * d_sun * 0.99);
    const double db = re * dr / (r_min * std::sqrt(r_min * r_min - re * re));
    const double rate = dc + da + db;
    // The two searches bisect [0, tf] alike until the penumbra's and the umbra's proofs
    // part, so most of their times are shared: one bisection evaluates both from the
    // same disc angles (the roots each search would find alone).
    auto both = shadow_roots_pair(
        [&](double t) {
          const disc_angles g = angles(eph.position_m(t), eph.sun_position_m(t));
          // penumbra_function, umbra_function
          return std::array<double, 2>{g.separation - (g.sun + g.earth), g.separation - (g.earth - g.sun)};
        },
        rate, 0.0, duration_s);
    events = std::move(both[0]);
    events.insert(events.end(), both[1].begin(), both[1].end());
  }
  events.push_back(0.0);
  events.push_back(duration_s);
  std::sort(events.begin(), events.end());
  events.erase(std::unique(events.begin(), events.end()), events.end());

  std::vector<thrust_availability::piece> pieces;
  using level = thrust_availability::level;
  for (std::size_t i = 0; i + 1 < events.size(); ++i) {
    const double a = events[i], b = events[i + 1], mid = 0.5 * (a + b);
    const vec3 r = eph.position_m(mid), sun = eph.sun_position_m(mid);
    level kind = level::full;
    if (model == eclipse_model::cylindrical)
      kind = cylindrical_shadow_function(r, sun) < 0 ? level::none : level::full;
    else
      kind = penumbra_function(r, sun) >= 0 ? level::full : umbra_function(r, sun) < 0 ? level::none : level::partial;
    if (kind != level::partial) {
      pieces.push_back({a, b, kind, {}});
      continue;
    }
    const auto profile = [&](double t) {
      return lit_fraction(eclipse_model::conical, eph.position_m(t), eph.sun_position_m(t));
    };
    for (const auto& p : thrust_availability::fit_partial(profile, a, b)) pieces.push_back(p);
  }
  out.availability = thrust_availability(duration_s, pieces);
  for (const auto& p : out.availability.pieces()) {
    if (p.kind == level::full) continue;
    if (!out.intervals_s.empty() && out.intervals_s.back()[1] == p.t0_s)
      out.intervals_s.back()[1] = p.t1_s;
    else
      out.intervals_s.push_back({p.t0_s, p.t1_s});
  }
  out.umbra_s = out.availability.unavailable_intervals();
  out.shadow_fraction = duration_s > 0 ? 1.0 - out.availability.integral(0.0, duration_s) / duration_s : 0.0;
  return out;
}

eclipse_timeline chief_eclipses(eclipse_model model, const chief_orbit& chief, planner_model_kind planner,
                                double epoch_julian_date, double duration_s) {
  struct cache_entry {
    eclipse_model model;
    planner_model_kind planner;
    double a, n, theta0, e, i, raan, omega, epoch, duration;
    eclipse_timeline value;
  };
  thread_local std::vector<cache_entry> cache;
  for (const auto& c : cache)
    if (c.model == model && c.planner == planner && c.a == chief.semi_major_axis_m && c.n == chief.mean_motion_rad_s &&
        c.theta0 == chief.theta0_rad && c.e == chief.eccentricity && c.i == chief.inclination_rad &&
        c.raan == chief.raan_rad && c.omega == chief.arg_perigee_rad && c.epoch == epoch_julian_date &&
        c.duration == duration_s)
      return c.value;
  eclipse_timeline out = chief_eclipses(model, chief_ephemeris(chief, planner, epoch_julian_date), duration_s);
  // 64 timelines of ~10 kB: a sweep's inner axis of up to 64 chiefs (a RAAN or epoch
  // axis) is computed once for all the values of its outer axes.
  if (cache.size() >= 64) cache.erase(cache.begin());
  cache.push_back({model, planner, chief.semi_major_axis_m, chief.mean_motion_rad_s, chief.theta0_rad,
                   chief.eccentricity, chief.inclination_rad, chief.raan_rad, chief.arg_perigee_rad, epoch_julian_date,
                   duration_s, out});
  return out;
}

}  // namespace roeopt
