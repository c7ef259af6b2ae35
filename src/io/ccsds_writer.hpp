#pragma once
// CCSDS Orbit Data Messages in KVN (CCSDS 502.0-B-3, "Orbit Data Messages"): the Orbit
// Parameter Message of a plan (the deputy's state at the epoch, its mass and one
// maneuver block per burn) and the Orbit Ephemeris Message of its trajectory. The
// writers format only: the states, burns and times come from src/solve (solve/
// plan_export.hpp) and the caller's epoch arithmetic; every epoch arrives as CCSDS ASCII
// time text ("YYYY-MM-DDThh:mm:ss.ffffff", UTC).
#include <string>
#include <vector>

#include "core/types.hpp"
#include "dynamics/orbital_elements.hpp"

namespace roeopt {

// The header and metadata both messages share.
struct odm_identity {
  std::string creation_date;          // CREATION_DATE, UTC
  std::string originator = "roeopt";  // ORIGINATOR
  std::string object_name;            // OBJECT_NAME
  std::string object_id;              // OBJECT_ID
  std::vector<std::string> comments;  // COMMENT lines after the header
};

// One maneuver block of an OPM.
struct opm_maneuver {
  std::string ignition_epoch;      // MAN_EPOCH_IGNITION
  double duration_s = 0;           // MAN_DURATION [s]
  double delta_mass_kg = 0;        // MAN_DELTA_MASS [kg], negative
  vec3 dv_rtn_mps = vec3::Zero();  // MAN_DV_1..3 in MAN_REF_FRAME RTN, written in km/s
};

struct opm_message {
  odm_identity identity;
  std::string epoch;      // EPOCH of the state vector
  cartesian_state state;  // EME2000 [m, m/s], written in km and km/s
  double mass_kg = 0;     // MASS [kg]
  std::vector<opm_maneuver> maneuvers;
};

struct oem_line {
  std::string epoch;
  cartesian_state state;  // EME2000 [m, m/s], written in km and km/s
};

struct oem_message {
  odm_identity identity;
  std::vector<oem_line> lines;  // at least one; START_TIME and STOP_TIME are the first and last epochs
};

// The messages' KVN text. Throw std::invalid_argument for what the standard forbids: an
// OEM without data lines, a non-negative MAN_DELTA_MASS, a non-finite number, a line of
// text (a name, a comment) holding a line break or longer than the KVN limit.
std::string opm_text(const opm_message& message);
std::string oem_text(const oem_message& message);

}  // namespace roeopt
