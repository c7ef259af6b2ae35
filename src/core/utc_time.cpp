#include "core/utc_time.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace roeopt {

namespace {

// Days from 1970-01-01 to a proleptic Gregorian date (H. Hinnant's days_from_civil).
long days_from_civil(long y, unsigned m, unsigned d) {
  y -= m <= 2;
  const long era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<long>(doe) - 719468;
}

// The inverse (civil_from_days).
void civil_from_days(long z, int& year, int& month, int& day) {
  z += 719468;
  const long era = (z >= 0 ? z : z - 146096) / 146097;
  const unsigned doe = static_cast<unsigned>(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  day = static_cast<int>(doy - (153 * mp + 2) / 5 + 1);
  month = static_cast<int>(mp < 10 ? mp + 3 : mp - 9);
  year = static_cast<int>(static_cast<long>(yoe) + era * 400 + (month <= 2));
}

int days_in_month(int year, int month) {
  static constexpr int days[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
  return month == 2 && leap ? 29 : days[month - 1];
}

// Days from 1970-01-01 to 2000-01-01, and J2000.0's 12:00 in seconds.
constexpr double j2000_from_unix_s = 10957.0 * 86400.0 + 43200.0;

[[noreturn]] void refuse(const std::string& rule) { throw std::invalid_argument(rule); }

// `width` decimal digits at text[pos], or -1.
int digits(const std::string& text, std::size_t pos, int width) {
  if (pos + static_cast<std::size_t>(width) > text.size()) return -1;
  int value = 0;
  for (int i = 0; i < width; ++i) {
    const char c = text[pos + static_cast<std::size_t>(i)];
    if (c < '0' || c > '9') return -1;
    value = value * 10 + (c - '0');
  }
  return value;
}

}  // namespace

utc_time utc_time::from_calendar(int year, int month, int day, int hour, int minute, double second) {
  if (year < first_year || year > last_year)
    refuse("the year must be in " + std::to_string(first_year) + "-" + std::to_string(last_year) +
           " (the Sun model's range; got " + std::to_string(year) + ")");
  if (month < 1 || month > 12) refuse("the month must be 01-12 (got " + std::to_string(month) + ")");
  if (day < 1 || day > days_in_month(year, month))
    refuse("the day must be 01-" + std::to_string(days_in_month(year, month)) + " in that month (got " +
           std::to_string(day) + ")");
  if (hour < 0 || hour > 23) refuse("the hour must be 00-23 (got " + std::to_string(hour) + ")");
  if (minute < 0 || minute > 59) refuse("the minute must be 00-59 (got " + std::to_string(minute) + ")");
  if (!(second >= 0 && second < 60)) refuse("the second must be in [0, 60)");
  const double unix_s =
      static_cast<double>(days_from_civil(year, static_cast<unsigned>(month), static_cast<unsigned>(day))) * 86400.0 +
      hour * 3600.0 + minute * 60.0 + second;
  return utc_time(unix_s - j2000_from_unix_s);
}

utc_time::calendar utc_time::to_calendar() const {
  const double unix_s = m_seconds + j2000_from_unix_s;
  const double day_index = std::floor(unix_s / 86400.0);
  double of_day = unix_s - day_index * 86400.0;
  calendar c{};
  civil_from_days(static_cast<long>(day_index), c.year, c.month, c.day);
  c.hour = static_cast<int>(of_day / 3600.0);
  of_day -= c.hour * 3600.0;
  c.minute = static_cast<int>(of_day / 60.0);
  c.second = of_day - c.minute * 60.0;
  return c;
}

std::string utc_time::ccsds(int decimals) const {
  if (decimals < 0 || decimals > 6) throw std::invalid_argument("utc_time::ccsds: decimals must be 0-6");
  // Round first, so that 59.9996 s with 3 decimals carries into the minute.
  const double scale = std::pow(10.0, decimals);
  const utc_time rounded(std::round(m_seconds * scale) / scale);
  const calendar c = rounded.to_calendar();
  const long units = std::lround(c.second * scale);
  const long whole = units / static_cast<long>(scale), fraction = units % static_cast<long>(scale);
  char text[48];
  if (decimals == 0)
    std::snprintf(text, sizeof text, "%04d-%02d-%02dT%02d:%02d:%02ld", c.year, c.month, c.day, c.hour, c.minute, whole);
  else
    std::snprintf(text, sizeof text, "%04d-%02d-%02dT%02d:%02d:%02ld.%0*ld", c.year, c.month, c.day, c.hour, c.minute,
                  whole, decimals, fraction);
  return text;
}

utc_time parse_utc_time(const std::string& text) {
  const std::string form = "give an ISO 8601 UTC time such as 2027-03-20T12:00:00Z";
  // YYYY-MM-DDThh:mm:ss
  const int year = digits(text, 0, 4), month = digits(text, 5, 2), day = digits(text, 8, 2);
  const int hour = digits(text, 11, 2), minute = digits(text, 14, 2), second = digits(text, 17, 2);
  if (text.size() < 19 || year < 0 || text[4] != '-' || month < 0 || text[7] != '-' || day < 0 || text[10] != 'T' ||
      hour < 0 || text[13] != ':' || minute < 0 || text[16] != ':' || second < 0)
    refuse("not a date and time: " + form + " (got '" + text + "')");
  std::size_t pos = 19;
  double fraction = 0;
  if (pos < text.size() && text[pos] == '.') {
    double scale = 0.1;
    std::size_t start = ++pos;
    while (pos < text.size() && text[pos] >= '0' && text[pos] <= '9') {
      if (pos - start < 9) fraction += (text[pos] - '0') * scale;
      scale /= 10;
      ++pos;
    }
    if (pos == start) refuse("a decimal point needs digits after it: " + form + " (got '" + text + "')");
  }
  int offset_minutes = 0;
  if (pos == text.size())
    refuse("no time zone: end the time with Z (UTC) or an offset such as +02:00 (got '" + text + "')");
  if (text[pos] == 'Z') {
    ++pos;
  } else if (text[pos] == '+' || text[pos] == '-') {
    const int oh = digits(text, pos + 1, 2), om = digits(text, pos + 4, 2);
    if (oh < 0 || pos + 3 >= text.size() || text[pos + 3] != ':' || om < 0 || oh > 23 || om > 59)
      refuse("a time-zone offset reads +hh:mm or -hh:mm (got '" + text.substr(pos) + "')");
    offset_minutes = (text[pos] == '+' ? 1 : -1) * (oh * 60 + om);
    pos += 6;
  } else {
    refuse("no time zone: end the time with Z (UTC) or an offset such as +02:00 (got '" + text + "')");
  }
  if (pos != text.size()) refuse("unexpected text after the time zone: " + form + " (got '" + text + "')");
  const utc_time local = utc_time::from_calendar(year, month, day, hour, minute, second + fraction);
  const utc_time utc = local.plus_seconds(-60.0 * offset_minutes);
  // The offset may carry the instant across a year boundary out of range.
  const int utc_year = utc.to_calendar().year;
  if (utc_year < utc_time::first_year || utc_year > utc_time::last_year)
    refuse("the year must be in 1950-2100 in UTC (the Sun model's range; got " + std::to_string(utc_year) + ")");
  return utc;
}

}  // namespace roeopt
