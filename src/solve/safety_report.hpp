#pragma once
// What the passive-safety assessment of a plan reports (solve/passive_safety.hpp; JSON
// `safety`, /summary/safety, the sweep table's min_rn_distance_m, ei_angle_deg and
// passively_safe), and what a config asks of it.
#include <cmath>
#include <optional>

namespace roeopt {

// Config `safety: {min_rn_distance_m: D}`: the smallest R-N distance allowed anywhere on
// the transfer (absent: no requirement, no passively_safe verdict).
struct safety_options {
  std::optional<double> min_rn_distance_m;  // [m], > 0
};

// The passive-safety figures of a plan (JSON `safety`, /summary/safety, the sweep table).
struct safety_report {
  double ei_angle_deg = NAN;            // angle between de and di at tf, in [0, 180] (NaN: one of them is zero)
  double min_rn_distance_m = NAN;       // the closed form at tf [m]
  double path_min_rn_distance_m = NAN;  // the worst instantaneous value along the transfer [m]
  double path_min_time_s = NAN;         // where it occurs [s]
  // The bracket half-width within which the path minimum's time was located (the
  // refinement's last spacing, see assess_passive_safety) [s].
  double path_time_resolution_s = NAN;
  double required_min_rn_distance_m = NAN;  // safety.min_rn_distance_m, NaN when not given
  std::optional<bool> passively_safe;       // path minimum >= required; empty without a requirement
};

}  // namespace roeopt
