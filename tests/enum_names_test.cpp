// Every enum with interface names (CLI, YAML, JSON, HDF5 codes) reads back what it
// writes, through its one name table (core/enum_names.hpp), and refuses other text.
#include <catch2/catch.hpp>

#include <set>
#include <string>

#include "dynamics/planner_model.hpp"
#include "dynamics/truth_propagation.hpp"
#include "solve/damped_newton.hpp"
#include "solve/impulsive.hpp"
#include "solve/solver.hpp"
#include "io/row_codes.hpp"
#include "sweep/point_row.hpp"

using namespace roeopt;

namespace {

// Values 0..count-1 of a contiguous enum: each name distinct, each read back to itself.
template <class Enum, class Parse>
void check_round_trip(int count, Parse parse) {
  std::set<std::string> seen;
  for (int k = 0; k < count; ++k) {
    const auto value = static_cast<Enum>(k);
    const std::string name = to_string(value);
    INFO("value " << k << " named '" << name << "'");
    CHECK(seen.insert(name).second);
    const auto back = parse(name);
    REQUIRE(back.has_value());
    CHECK(*back == value);
  }
  CHECK_FALSE(parse("no-such-name").has_value());
  CHECK_FALSE(parse("").has_value());
}

}  // namespace

TEST_CASE("enum names round-trip through their one table", "[unit]") {
  check_round_trip<newton_status>(5, newton_status_from_string);
  check_round_trip<sweep::point_status>(3, sweep::point_status_from_string);
  check_round_trip<sweep::warm_start_kind>(4, sweep::warm_start_kind_from_string);
  check_round_trip<planner_model_kind>(3, planner_model_kind_from_string);
  check_round_trip<truth_model>(2, truth_model_from_string);
  check_round_trip<impulsive_status>(3, impulsive_status_from_string);
  check_round_trip<solve_status>(3, solve_status_from_string);
  check_round_trip<solve_path>(static_cast<int>(solve_path::singular_arc) + 1, solve_path_from_string);
  check_round_trip<jacobian_method>(2, jacobian_method_from_string);
  check_round_trip<termination_type>(static_cast<int>(termination_type::verification_failed) + 1,
                                     termination_type_from_string);
  // The truth model's config spelling "two_body" is read as well as "two-body".
  CHECK(truth_model_from_string("two_body") == truth_model::two_body);
}

namespace {

// Every enumerator that has a name (values 0..63 whose name reads back to them) has
// exactly one file code, and codes and enumerators map both ways.
template <class Enum, std::size_t Count, class Parse>
void check_codes_cover(const std::array<Enum, Count>& by_code, Parse parse) {
  std::set<int> codes;
  for (int k = 0; k < 64; ++k) {
    const auto value = static_cast<Enum>(k);
    if (parse(to_string(value)) != value) continue;  // not an enumerator
    INFO("enumerator " << to_string(value));
    const int code = row_codes::code_of(by_code, value);
    CHECK(codes.insert(code).second);
    CHECK(row_codes::enum_of(by_code, code) == value);
  }
  CHECK(codes.size() == Count);
  CHECK_FALSE(row_codes::enum_of(by_code, -1).has_value());
  CHECK_FALSE(row_codes::enum_of(by_code, static_cast<long long>(Count)).has_value());
}

}  // namespace

TEST_CASE("the sweep files' enum codes are the documented contract and cover every enumerator", "[unit]") {
  // The `codes` attributes of /points/status, warm_start_kind and solve_path (and the
  // journal's bytes): appending is compatible, reordering is a new schema_version.
  CHECK(row_codes::codes_of(row_codes::point_status_by_code) == "0=converged,1=infeasible,2=failed");
  CHECK(row_codes::codes_of(row_codes::warm_start_kind_by_code) == "0=cold,1=extrapolated,2=parent,3=structure");
  CHECK(row_codes::codes_of(row_codes::solve_path_by_code) ==
        "0=none,1=free_drift,2=warm,3=warm_fallback,4=warm_structure,5=cold,6=monotone,7=levenberg_marquardt,"
        "8=smoothing,9=thrust_ramp,10=impulsive_seed,11=singular_arc");
  check_codes_cover(row_codes::point_status_by_code, sweep::point_status_from_string);
  check_codes_cover(row_codes::warm_start_kind_by_code, sweep::warm_start_kind_from_string);
  check_codes_cover(row_codes::solve_path_by_code, solve_path_from_string);
}
