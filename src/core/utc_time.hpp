#pragma once
// A UTC instant: the config's `epoch` (README, "The config file"), the Sun's argument (Julian
// centuries from J2000) and the time stamps of the exports (CCSDS 502.0-B-3 ASCII time
// code A, "YYYY-MM-DDThh:mm:ss.sss"). Days are 86400 s: a leap second inside a transfer
// shifts later stamps by that second, far below the Sun model's accuracy (~0.01 deg, i.e.
// ~2.4 min of the Sun's apparent motion) and below what a stamp to the millisecond needs
// for a plan whose burns last minutes. The Sun model wants TT, not UTC; TT - UTC = 69.184 s
// since 2017 moves the Sun by 0.0008 deg, a tenth of its accuracy, so UTC is used as it is.
#include <string>

namespace roeopt {

class utc_time {
 public:
  // The accepted years of an epoch: the low-precision Sun's stated range (1950-2100).
  static constexpr int first_year = 1950;
  static constexpr int last_year = 2100;

  utc_time() = default;
  // From a calendar date and time of day (UTC); throws std::invalid_argument naming the
  // rule for a field out of range (month 1-12, day of that month, hour 0-23, minute 0-59,
  // second in [0, 60)) or a year outside [first_year, last_year].
  static utc_time from_calendar(int year, int month, int day, int hour, int minute, double second);
  static utc_time from_seconds_since_j2000(double seconds) { return utc_time(seconds); }

  // Seconds since J2000.0 = 2000-01-01T12:00:00 UTC (86400-s days).
  double seconds_since_j2000() const { return m_seconds; }
  double days_since_j2000() const { return m_seconds / 86400.0; }
  double julian_date() const { return 2451545.0 + days_since_j2000(); }
  double julian_centuries_since_j2000() const { return days_since_j2000() / 36525.0; }
  utc_time plus_seconds(double seconds) const { return utc_time(m_seconds + seconds); }
  double seconds_since(const utc_time& earlier) const { return m_seconds - earlier.m_seconds; }

  struct calendar {
    int year, month, day, hour, minute;
    double second;
  };
  calendar to_calendar() const;
  // "2027-03-20T12:00:00.000" with `decimals` digits of the second (0-6), rounded, no
  // zone letter: CCSDS 502.0-B-3 sec. 7.5.10 (ASCII time code A); iso8601() appends "Z".
  std::string ccsds(int decimals = 3) const;
  std::string iso8601(int decimals = 3) const { return ccsds(decimals) + "Z"; }

 private:
  explicit utc_time(double seconds) : m_seconds(seconds) {}
  double m_seconds = 0;
};

// Parses ISO 8601 "YYYY-MM-DDThh:mm:ss[.s...]" followed by "Z" or an offset "+hh:mm" /
// "-hh:mm" (converted to UTC), a lower-case "t"/"z" or a space for "T" refused. Throws
// std::invalid_argument with the rule (the caller names the key and line): a malformed
// text, a missing zone, a field out of range, or a year outside 1950-2100.
utc_time parse_utc_time(const std::string& text);

}  // namespace roeopt
