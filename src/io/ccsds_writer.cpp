// The clauses cited are those of CCSDS 502.0-B-3 (April 2023), checked against the text
// as transcribed in the ccsds-ndm project's docs/ccsds-books/odm.rst: the OPM in sec. 3
// (3.2.2 header, table 3-1; 3.2.3 metadata, table 3-2; 3.2.4 data, table 3-3, with
// 3.2.4.7 MAN_DELTA_MASS negative, 3.2.4.8 every maneuver parameter repeated per maneuver
// in table 3-3's order, 3.2.4.9 the conditional spacecraft parameters, MASS, required
// once a maneuver is given), the OEM in sec. 5 (5.2.2 header, table 5-2; 5.2.3 metadata,
// table 5-3, 5.2.3.3 one metadata group before each ephemeris block; 5.2.4 ephemeris data
// lines, 5.2.4.1 one line per time tag, 5.2.4.3 items separated by blanks), and the KVN
// syntax in sec. 7: lines of at most 255 characters (sec. 7.3), "KEYWORD = value" (7.4),
// real numbers with an optional exponent (7.5), units optional in square brackets after a
// value (7.7.1.1, as an independent KVN reader cites it; the transcription's condensed
// sec. 7 words this as units fixed by the tables, and Orekit's writers emit them only on
// request while its parsers accept them), COMMENT lines (7.8).
#include "io/ccsds_writer.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace roeopt {

namespace {

constexpr std::size_t kvn_line_limit = 255;  // sec. 7.3: the longest line, terminator excluded

// A text value on one line (sec. 7.3): no line break, within the line limit.
const std::string& one_line(const std::string& text, const char* what) {
  if (text.find_first_of("\r\n") != std::string::npos)
    throw std::invalid_argument(std::string("CCSDS KVN: ") + what + " holds a line break");
  if (text.size() + 32 > kvn_line_limit)
    throw std::invalid_argument(std::string("CCSDS KVN: ") + what + " is longer than a KVN line allows");
  return text;
}

// A real number: 16 significant digits in exponent form ("1.234567890123457e+03"),
// which sec. 7.5 allows for real values (7.5 also leaves the precision to the exchange
// partners) and which carries every figure the solve computes.
std::string real(double value, const char* what) {
  if (!std::isfinite(value)) throw std::invalid_argument(std::string("CCSDS KVN: ") + what + " is not finite");
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.15e", value);
  return buffer;
}

class kvn {
 public:
  kvn& line(const std::string& keyword, const std::string& value, const char* units = nullptr) {
    m_out << keyword << " = " << value;
    if (units) m_out << " [" << units << "]";
    m_out << "\n";
    return *this;
  }
  kvn& comment(const std::string& text) {
    m_out << "COMMENT " << one_line(text, "a comment") << "\n";
    return *this;
  }
  kvn& blank() {
    m_out << "\n";
    return *this;
  }
  kvn& raw(const std::string& text) {
    m_out << text << "\n";
    return *this;
  }
  std::string str() const { return m_out.str(); }

 private:
  std::ostringstream m_out;
};

// Header (OPM 3.2.2, table 3-1; OEM 5.2.2, table 5-2): the version first, then COMMENT,
// CREATION_DATE, ORIGINATOR (the optional CLASSIFICATION and MESSAGE_ID are not given).
// 502.0-B-3 is version 3.0 of both messages.
void header(kvn& out, const char* version_keyword, const odm_identity& id) {
  out.line(version_keyword, "3.0");
  for (const auto& c : id.comments) out.comment(c);
  out.line("CREATION_DATE", one_line(id.creation_date, "CREATION_DATE"));
  out.line("ORIGINATOR", one_line(id.originator, "ORIGINATOR"));
}

// The metadata keywords both messages share, in the tables' order (OPM table 3-2, OEM
// table 5-3; the optional REF_FRAME_EPOCH, between REF_FRAME and TIME_SYSTEM, not given):
// OBJECT_NAME, OBJECT_ID, CENTER_NAME, REF_FRAME, TIME_SYSTEM. The chief's elements are
// taken as mean-equator-and-equinox-of-J2000 ones, so the frame is EME2000.
void object_metadata(kvn& out, const odm_identity& id) {
  out.line("OBJECT_NAME", one_line(id.object_name, "OBJECT_NAME"));
  out.line("OBJECT_ID", one_line(id.object_id, "OBJECT_ID"));
  out.line("CENTER_NAME", "EARTH");
  out.line("REF_FRAME", "EME2000");
  out.line("TIME_SYSTEM", "UTC");
}

}  // namespace

std::string opm_text(const opm_message& m) {
  kvn out;
  header(out, "CCSDS_OPM_VERS", m.identity);
  out.blank();
  object_metadata(out, m.identity);  // an OPM's metadata has no META_START / META_STOP (3.2.3)
  out.blank();
  // State vector (3.2.4): EPOCH, then position [km] and velocity [km/s].
  out.comment("State vector of the deputy at the epoch (osculating, EME2000)");
  out.line("EPOCH", one_line(m.epoch, "EPOCH"));
  const vec3& r = m.state.position_m;
  const vec3& v = m.state.velocity_mps;
  out.line("X", real(r.x() / 1e3, "X"), "km")
      .line("Y", real(r.y() / 1e3, "Y"), "km")
      .line("Z", real(r.z() / 1e3, "Z"), "km")
      .line("X_DOT", real(v.x() / 1e3, "X_DOT"), "km/s")
      .line("Y_DOT", real(v.y() / 1e3, "Y_DOT"), "km/s")
      .line("Z_DOT", real(v.z() / 1e3, "Z_DOT"), "km/s");
  out.blank();
  // Spacecraft parameters (3.2.4, table 3-3): MASS, conditional on a maneuver (3.2.4.9;
  // the mass the maneuvers' MAN_DELTA_MASS start from).
  out.comment("Spacecraft mass at the epoch");
  out.line("MASS", real(m.mass_kg, "MASS"), "kg");
  // Maneuver parameters (3.2.4, table 3-3): every keyword repeats for each maneuver, in
  // this order (3.2.4.8): MAN_EPOCH_IGNITION, MAN_DURATION, MAN_DELTA_MASS (negative,
  // 3.2.4.7), MAN_REF_FRAME, MAN_DV_1..3.
  for (std::size_t k = 0; k < m.maneuvers.size(); ++k) {
    const opm_maneuver& b = m.maneuvers[k];
    if (!(b.delta_mass_kg < 0))
      throw std::invalid_argument("CCSDS OPM: MAN_DELTA_MASS of maneuver " + std::to_string(k + 1) +
                                  " must be negative (mass is spent)");
    out.blank();
    out.comment("Burn " + std::to_string(k + 1) + " of " + std::to_string(m.maneuvers.size()) +
                ": finite burn; MAN_DV is the integral of T/m over it in the deputy's RTN frame");
    out.line("MAN_EPOCH_IGNITION", one_line(b.ignition_epoch, "MAN_EPOCH_IGNITION"));
    out.line("MAN_DURATION", real(b.duration_s, "MAN_DURATION"), "s");
    out.line("MAN_DELTA_MASS", real(b.delta_mass_kg, "MAN_DELTA_MASS"), "kg");
    out.line("MAN_REF_FRAME", "RTN");
    out.line("MAN_DV_1", real(b.dv_rtn_mps.x() / 1e3, "MAN_DV_1"), "km/s");
    out.line("MAN_DV_2", real(b.dv_rtn_mps.y() / 1e3, "MAN_DV_2"), "km/s");
    out.line("MAN_DV_3", real(b.dv_rtn_mps.z() / 1e3, "MAN_DV_3"), "km/s");
  }
  return out.str();
}

std::string oem_text(const oem_message& m) {
  if (m.lines.empty()) throw std::invalid_argument("CCSDS OEM: an ephemeris needs at least one data line");
  kvn out;
  header(out, "CCSDS_OEM_VERS", m.identity);
  out.blank();
  // Metadata (5.2.3, table 5-3) between META_START and META_STOP, START_TIME and STOP_TIME after
  // TIME_SYSTEM (the optional USEABLE_START/STOP_TIME and INTERPOLATION are not given).
  out.raw("META_START");
  object_metadata(out, m.identity);
  out.line("START_TIME", one_line(m.lines.front().epoch, "START_TIME"));
  out.line("STOP_TIME", one_line(m.lines.back().epoch, "STOP_TIME"));
  out.raw("META_STOP");
  out.blank();
  // Ephemeris data lines (5.2.4): the epoch, X Y Z [km], X_DOT Y_DOT Z_DOT [km/s] on one
  // line (5.2.4.1), separated by blanks (5.2.4.3); position and velocity are mandatory
  // (5.2.4.2) and the units fixed by table 5-3's data description, not written.
  for (const oem_line& l : m.lines) {
    std::ostringstream text;
    text << one_line(l.epoch, "an ephemeris epoch");
    for (int k = 0; k < 3; ++k) text << ' ' << real(l.state.position_m[k] / 1e3, "an ephemeris position");
    for (int k = 0; k < 3; ++k) text << ' ' << real(l.state.velocity_mps[k] / 1e3, "an ephemeris velocity");
    out.raw(text.str());
  }
  return out.str();
}

}  // namespace roeopt
