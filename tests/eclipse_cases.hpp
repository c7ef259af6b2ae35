#pragma once
// The shadowed thesis case the eclipse tests share: case B (thesis 5.2.1) on an i = 98 deg
// chief at 2027-03-20T12:00Z (the March equinox, so the RAAN sets the shadow fraction),
// with the Earth's shadow on (README, "Eclipses").
#include <string>

#include "io/case_config.hpp"

namespace roeopt::test {

// Its config text; `eclipse` is the model (conical, cylindrical, none), and without
// `with_epoch` the epoch an eclipse requires is left out.
inline std::string case_b_eclipse_text(double raan_deg, double accel_mps2, const std::string& eclipse = "conical",
                                       bool with_epoch = true) {
  return "chief:\n  semi_major_axis_km: 7121\n  eccentricity: 0.001\n  inclination_deg: 98\n  raan_deg: " +
         std::to_string(raan_deg) +
         "\n  arg_perigee_deg: 0\n  mean_anomaly_deg: 0\n"
         "deputy:\n  mass_kg: 350\n  isp_s: 762.6568\n  thrust_accel_mps2: " +
         std::to_string(accel_mps2) +
         "\nmaneuver:\n  revolutions: 2\n  roe_initial_m: [50, -10000, 230, -50]\n"
         "  roe_final_m: [0, -5000, 150, 0]\n" +
         (with_epoch ? "epoch: 2027-03-20T12:00:00Z\n" : "") + "eclipse:\n  model: " + eclipse + "\n";
}

inline case_config case_b_eclipse(double raan_deg, double accel_mps2, const std::string& eclipse = "conical",
                                  const std::string& source = "case-b-eclipse.yaml") {
  return config_document::parse(case_b_eclipse_text(raan_deg, accel_mps2, eclipse), source).resolve();
}

}  // namespace roeopt::test
