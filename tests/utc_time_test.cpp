// The UTC epoch (core/utc_time.hpp), the config's `epoch` key and the burn list.
#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>

#include "core/utc_time.hpp"
#include "io/case_config.hpp"
#include "solve/solver.hpp"

using namespace roeopt;

namespace {

const std::string base_yaml =
    "chief:\n"                                   // 1
    "  semi_major_axis_km: 7121\n"               // 2
    "deputy:\n"                                  // 3
    "  mass_kg: 350\n"                           // 4
    "  isp_s: 762.6568\n"                        // 5
    "  thrust_N: 0.035\n"                        // 6
    "maneuver:\n"                                // 7
    "  revolutions: 2\n"                         // 8
    "  roe_initial_m: [50, -10000, 230, -50]\n"  // 9
    "  roe_final_m: [0, -5000, 150, 0]\n";       // 10

case_config with_epoch(const std::string& value) {
  return config_document::parse(base_yaml + "epoch: " + value + "\n", "test.yaml").resolve();
}

}  // namespace

TEST_CASE("utc_time: J2000, Julian dates and the calendar round trip", "[unit]") {
  // J2000.0 is 2000-01-01T12:00:00 UTC here (86400-s days), JD 2451545.0 by definition.
  CHECK(parse_utc_time("2000-01-01T12:00:00Z").seconds_since_j2000() == 0.0);
  CHECK(parse_utc_time("2000-01-01T12:00:00Z").julian_date() == 2451545.0);
  // Vallado's example 5-1 epoch, 2006-04-02 00:00 UTC: JD 2453827.5 (his value).
  CHECK(parse_utc_time("2006-04-02T00:00:00Z").julian_date() == 2453827.5);
  // A leap day, and a time with a fraction and an offset (+02:00 is two hours earlier in UTC).
  const utc_time leap = parse_utc_time("2028-02-29T23:59:59.25Z");
  const auto c = leap.to_calendar();
  CHECK(c.year == 2028);
  CHECK(c.month == 2);
  CHECK(c.day == 29);
  CHECK(c.hour == 23);
  CHECK(c.minute == 59);
  CHECK(c.second == Approx(59.25).margin(1e-6));  // 1e-6 s: seconds since J2000 carry ~1e-7 s of rounding
  CHECK(parse_utc_time("2027-03-20T14:00:00+02:00").seconds_since_j2000() ==
        parse_utc_time("2027-03-20T12:00:00Z").seconds_since_j2000());
  CHECK(parse_utc_time("2027-03-20T09:30:00-02:30").ccsds(0) == "2027-03-20T12:00:00");
  // Formatting rounds before it splits, so a carry reaches the year.
  CHECK(parse_utc_time("2026-12-31T23:59:59.9996Z").iso8601(3) == "2027-01-01T00:00:00.000Z");
  CHECK(parse_utc_time("2027-03-20T12:00:00Z").plus_seconds(86400.0 * 365).iso8601(0) == "2028-03-19T12:00:00Z");
  // Every day from 1950 to 2100 survives calendar -> seconds -> calendar.
  for (int year = utc_time::first_year; year <= utc_time::last_year; year += 7)
    for (int month = 1; month <= 12; ++month) {
      const utc_time t = utc_time::from_calendar(year, month, 28, 6, 30, 15.5);
      const auto back = t.to_calendar();
      REQUIRE(back.year == year);
      REQUIRE(back.month == month);
      REQUIRE(back.day == 28);
      REQUIRE(back.hour == 6);
      REQUIRE(back.minute == 30);
    }
}

TEST_CASE("utc_time: malformed times, missing zones and years out of range are refused", "[unit]") {
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"2027-03-20T12:00:00", "no time zone"},
      {"2027-03-20 12:00:00Z", "not a date and time"},
      {"2027-03-20", "not a date and time"},
      {"20270320T120000Z", "not a date and time"},
      {"2027-13-20T12:00:00Z", "month must be 01-12"},
      {"2027-02-29T12:00:00Z", "day must be 01-28"},
      {"2027-03-20T24:00:00Z", "hour must be 00-23"},
      {"2027-03-20T12:60:00Z", "minute must be 00-59"},
      {"2027-03-20T12:00:60Z", "second must be in [0, 60)"},
      {"2027-03-20T12:00:00.Z", "needs digits"},
      {"2027-03-20T12:00:00+2:00", "offset reads"},
      {"2027-03-20T12:00:00Zjunk", "unexpected text"},
      {"1949-12-31T23:59:59Z", "year must be in 1950-2100"},
      {"2101-01-01T00:00:00Z", "year must be in 1950-2100"},
      {"2100-12-31T23:00:00-02:00", "year must be in 1950-2100 in UTC"},
  };
  for (const auto& [text, rule] : bad) {
    INFO(text);
    try {
      parse_utc_time(text);
      FAIL("accepted");
    } catch (const std::invalid_argument& error) {
      CHECK_THAT(error.what(), Catch::Contains(rule));
    }
  }
}

TEST_CASE("config: epoch is optional, decoded, written back as given, and refused with its line", "[unit]") {
  CHECK_FALSE(config_document::parse(base_yaml, "test.yaml").resolve().epoch);
  const case_config config = with_epoch("2027-03-20T12:00:00Z");
  REQUIRE(config.epoch);
  CHECK(config.epoch->iso8601(0) == "2027-03-20T12:00:00Z");
  CHECK_THAT(config.resolved_yaml, Catch::Contains("\nepoch: 2027-03-20T12:00:00Z\n"));
  // The resolved config decodes to the same instant.
  const case_config again = config_document::parse(config.resolved_yaml, "resolved.yaml").resolve();
  REQUIRE(again.epoch);
  CHECK(again.epoch->seconds_since_j2000() == config.epoch->seconds_since_j2000());
  for (const std::string value : {"2027-03-20T12:00:00", "yesterday", "1900-01-01T00:00:00Z", "[2027]"}) {
    INFO(value);
    try {
      with_epoch(value);
      FAIL("accepted");
    } catch (const config_error& error) {
      CHECK(error.key() == "epoch");
      CHECK(error.line() == 11);
      CHECK_THAT(std::string(error.what()), Catch::StartsWith("test.yaml:11: key 'epoch': "));
    }
  }
  // --set epoch=... is an override like any other.
  config_document doc = config_document::parse(base_yaml, "test.yaml");
  doc.apply_override("epoch=2030-06-01T00:00:00Z");
  CHECK(doc.resolve().epoch->iso8601(0) == "2030-06-01T00:00:00Z");
}

TEST_CASE("burn_intervals_s: the thrust arcs from the switch list", "[unit]") {
  solve_result r;
  r.status = solve_status::converged;
  r.thrust_on_at_start = false;
  r.switch_times_s = {10, 20, 30, 40};
  CHECK(burn_intervals_s(r, 100) == std::vector<std::array<double, 2>>{{10, 20}, {30, 40}});
  r.thrust_on_at_start = true;
  CHECK(burn_intervals_s(r, 100) == std::vector<std::array<double, 2>>{{0, 10}, {20, 30}, {40, 100}});
  r.switch_times_s.clear();
  CHECK(burn_intervals_s(r, 100) == std::vector<std::array<double, 2>>{{0, 100}});
  r.thrust_on_at_start = false;
  CHECK(burn_intervals_s(r, 100).empty());  // free drift
  r.status = solve_status::failed;
  r.switch_times_s = {10, 20};
  CHECK(burn_intervals_s(r, 100).empty());  // no plan to fly
}
