#pragma once
// The resolved config: the whole case as YAML with every default filled in, in a stable
// order, each alternative spelt as it was given. It re-parses to an identical case_config
// (its numbers are format_round_trip's). Internal to src/io.
#include <cstddef>
#include <string>

#include "io/case_config.hpp"

namespace roeopt {

// What the case_config does not hold exactly: which of each pair of alternative keys was
// given, with its value as written, the specific impulse, and the length of the guess's lists.
struct config_as_written {
  bool altitude = false;      // chief.altitude_km (else semi_major_axis_km)
  double axis_km = 0;         // the one given
  double isp_s = 0;           // deputy.isp_s (the case holds the exhaust velocity)
  bool thrust_accel = false;  // deputy.thrust_accel_mps2 (else thrust_N)
  double thrust_accel_mps2 = 0;
  bool revolutions = false;  // maneuver.revolutions (else duration_s)
  double revolutions_value = 0;
  std::size_t lambda0_entries = 0;  // guess.lambda0: 4 or 6
  bool reach_direction = false;     // guess.reach_direction given
  std::string epoch_text;           // epoch, as written (an offset kept)
};

std::string write_resolved_yaml(const case_config& config, const config_as_written& written);

}  // namespace roeopt
