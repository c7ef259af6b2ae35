// Sweeps: grid, continuation order, runner, sweep files, journal, tables, CLI.
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>

#include "io/hdf5_file.hpp"
#include "io/sweep_config.hpp"
#include "io/sweep_session.hpp"
#include "io/sweep_table.hpp"
#include "io/output_lock.hpp"
#include "io/sweep_journal.hpp"
#include "roeopt_version.hpp"
#include "run_roeopt.hpp"
#include "sweep/sweep_grid.hpp"
#include "sweep/sweep_runner.hpp"
#include "sweep_runner_golden.hpp"

using namespace roeopt;
using namespace roeopt::sweep;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const auto dir = fs::temp_directory_path() / ("roeopt-sweep-test-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const auto path = dir / name;
  fs::remove_all(path);
  return path;
}

void write_text(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A base config next to the sweep file (rephasing at 750 km, as configs/rephasing-750km.yaml).
const char* const base_yaml = R"(chief:
  altitude_km: 750
deputy:
  mass_kg: 350
  isp_s: 762.6568
  thrust_accel_mps2: 1.0e-4
maneuver:
  revolutions: 2
  roe_initial_m: [100, 0, 0, 0]
  roe_final_m: [100, 1000, 0, 0]
)";

fs::path sweep_dir(const std::string& name) {
  const auto dir = scratch(name);
  write_text(dir / "base.yaml", base_yaml);
  return dir;
}

std::string config_error_text(const std::string& sweep_text) {
  const auto dir = sweep_dir("bad");
  write_text(dir / "s.yaml", sweep_text);
  try {
    const auto sweep = parse_sweep(sweep_text, (dir / "s.yaml").string());
    sweep_expander expander(sweep);
    for (std::int64_t id = 0; id < sweep.size(); ++id) expander.point_config(id);
  } catch (const config_error& e) {
    return e.what();
  }
  return "";
}

// A fake solve: deterministic in (id, guess), so any change of the warm-start parent
// shows in the result; ids divisible by 7 fail, 11 throw, 13 are infeasible.
solve_result fake_solve(std::int64_t id, const std::optional<costate_guess>& guess) {
  if (id % 11 == 5) throw std::runtime_error("boom " + std::to_string(id));
  solve_result r;
  r.iterations = guess ? 2 : 9;
  r.min_thrust_N = 0.01 * static_cast<double>(id);
  if (id % 13 == 3) {
    r.status = solve_status::infeasible;
    return r;
  }
  if (id % 7 == 4) {
    r.status = solve_status::failed;
    r.message = "fake failure";
    return r;
  }
  r.status = solve_status::converged;
  r.warm_started = guess.has_value();
  r.burn_arcs = 2;
  r.lambda0 = vec6::Constant(static_cast<double>(id));
  if (guess) r.lambda0 += 0.5 * guess->lambda0;
  r.lambda_m0 = 1.0;
  r.delta_v_mps = r.lambda0[0];
  r.switch_times_s = {1.0, static_cast<double>(id)};
  return r;
}

std::map<std::int64_t, point_row> run_fake(const continuation_plan& plan, id_range range, int threads,
                                           const std::vector<point_row>& known = {},
                                           const std::atomic<bool>* stop = nullptr, int* solves = nullptr,
                                           run_outcome* outcome = nullptr) {
  sweep_runner runner(plan, range);
  std::map<std::int64_t, point_row> known_by_id;
  for (const auto& row : known) {
    runner.add_known(row);
    known_by_id[row.point_id] = row;
  }
  for (const auto id : runner.seeds_needed()) runner.add_seed(known_by_id.at(id));
  std::map<std::int64_t, point_row> rows;
  std::atomic<int> calls{0};
  runner_callbacks callbacks;
  callbacks.solve = [&](std::int64_t id, const std::optional<costate_guess>& guess) {
    ++calls;
    return fake_solve(id, guess);
  };
  callbacks.record = [&](const point_row& row) {
    REQUIRE(rows.count(row.point_id) == 0);
    rows[row.point_id] = row;
  };
  runner_options options;
  options.threads = threads;
  options.stop = stop;
  const auto result = runner.run(callbacks, options);
  if (solves) *solves = calls.load();
  if (outcome) *outcome = result;
  return rows;
}

bool same_value(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }
// Both missing, or both present and the same (NaN equal to NaN).
bool same_value(const std::optional<double>& a, const std::optional<double>& b) {
  return a.has_value() == b.has_value() && (!a || same_value(*a, *b));
}
bool same_value(const std::optional<std::array<double, 6>>& a, const std::optional<std::array<double, 6>>& b) {
  if (a.has_value() != b.has_value()) return false;
  for (std::size_t i = 0; a && i < 6; ++i)
    if (!same_value((*a)[i], (*b)[i])) return false;
  return true;
}

// Every column except solve_time_s (wall time is not reproducible).
void require_same_rows(const std::vector<point_row>& a, const std::vector<point_row>& b) {
  REQUIRE(a.size() == b.size());
  for (std::size_t r = 0; r < a.size(); ++r) {
    INFO("row " << r << " point " << a[r].point_id);
    REQUIRE(a[r].point_id == b[r].point_id);
    REQUIRE(a[r].status == b[r].status);
    REQUIRE(a[r].message == b[r].message);
    REQUIRE(a[r].warm_start_from == b[r].warm_start_from);
    REQUIRE(a[r].iterations == b[r].iterations);
    REQUIRE(a[r].burn_arcs == b[r].burn_arcs);
    REQUIRE(a[r].thrust_on_at_start == b[r].thrust_on_at_start);
    for (auto field :
         {&point_row::delta_v_mps, &point_row::propellant_kg, &point_row::final_mass_kg, &point_row::burn_time_s,
          &point_row::terminal_error_m, &point_row::min_thrust_N, &point_row::optimality_gap, &point_row::lambda_m0,
          &point_row::thrust_N, &point_row::isp_s, &point_row::payload_kg, &point_row::delta_v_without_eclipse_mps})
      REQUIRE(same_value(a[r].*field, b[r].*field));
    REQUIRE(same_value(a[r].lambda0, b[r].lambda0));
    REQUIRE(a[r].warm_start_kind == b[r].warm_start_kind);
    REQUIRE(a[r].solve_path == b[r].solve_path);
    REQUIRE(a[r].reach_minimiser == b[r].reach_minimiser);
    REQUIRE(a[r].switch_times_s == b[r].switch_times_s);
    for (auto field : {&point_row::truth_terminal_error_m, &point_row::truth_delta_v_change_mps})
      REQUIRE(same_value(a[r].*field, b[r].*field));
    REQUIRE(a[r].truth_refine_iterations == b[r].truth_refine_iterations);
  }
}

std::vector<point_row> values_of(const std::map<std::int64_t, point_row>& rows) {
  std::vector<point_row> out;
  for (const auto& [id, row] : rows) out.push_back(row);
  return out;
}

}  // namespace

TEST_CASE("sweep grid numbers points row-major, last axis fastest", "[unit]") {
  const sweep_grid grid({3, 4, 5});
  REQUIRE(grid.size() == 60);
  REQUIRE(grid.stride(2) == 1);
  REQUIRE(grid.stride(0) == 20);
  for (std::int64_t id = 0; id < grid.size(); ++id) REQUIRE(grid.id_of(grid.index_of(id)) == id);
  REQUIRE(grid.index_of(23) == std::vector<std::size_t>{1, 0, 3});
  REQUIRE_THROWS(sweep_grid({3, 0}));
  REQUIRE_THROWS(sweep_grid(std::vector<std::size_t>{}));
}

TEST_CASE("continuation plan is a spanning tree of grid neighbours, in valid stage order", "[unit]") {
  for (const auto& sizes : std::vector<std::vector<std::size_t>>{{1}, {7}, {6}, {5, 8}, {4, 1, 3}, {3, 4, 5}, {1, 1}}) {
    const sweep_grid grid(sizes);
    const continuation_plan plan(grid);
    std::vector<int> seen(static_cast<std::size_t>(grid.size()), 0);
    std::vector<int> stage_of(static_cast<std::size_t>(grid.size()), -1);
    for (std::size_t s = 0; s < plan.stages().size(); ++s)
      for (const auto& c : plan.stages()[s])
        for (std::int64_t k = 0; k < c.count; ++k) {
          const auto id = c.at(k);
          ++seen[static_cast<std::size_t>(id)];
          stage_of[static_cast<std::size_t>(id)] = static_cast<int>(s);
          const auto parent = plan.parent(id);
          if (k > 0) REQUIRE(parent == c.at(k - 1));
          if (k == 0 && s > 0) REQUIRE(stage_of[static_cast<std::size_t>(parent)] < static_cast<int>(s));
        }
    for (int n : seen) REQUIRE(n == 1);
    REQUIRE(plan.parent(plan.root()) == -1);
    for (std::int64_t id = 0; id < grid.size(); ++id) {
      if (id == plan.root()) continue;
      const auto a = grid.index_of(id), b = grid.index_of(plan.parent(id));
      std::size_t differing = 0, step = 0;
      for (std::size_t d = 0; d < a.size(); ++d)
        if (a[d] != b[d]) {
          ++differing;
          step = a[d] > b[d] ? a[d] - b[d] : b[d] - a[d];
        }
      REQUIRE(differing == 1);
      REQUIRE(step == 1);
      int depth = 0;
      for (auto p = id; p != plan.root(); p = plan.parent(p)) REQUIRE(++depth <= grid.size());
    }
  }
}

TEST_CASE("shards are contiguous and cover every point once", "[unit]") {
  for (int n : {1, 2, 3, 7}) {
    std::int64_t next = 0;
    for (int k = 1; k <= n; ++k) {
      const auto r = shard_range(101, k, n);
      REQUIRE(r.begin == next);
      next = r.end;
    }
    REQUIRE(next == 101);
  }
  REQUIRE_THROWS(shard_range(10, 0, 2));
  REQUIRE_THROWS(shard_range(10, 3, 2));
}

TEST_CASE("runner results do not depend on thread count; exceptions become failed rows", "[unit]") {
  const sweep_grid grid({9, 12});
  const continuation_plan plan(grid);
  const id_range all{0, grid.size()};
  const auto one = run_fake(plan, all, 1);
  REQUIRE(static_cast<std::int64_t>(one.size()) == grid.size());
  for (int threads : {2, 4}) require_same_rows(values_of(one), values_of(run_fake(plan, all, threads)));
  const auto& thrown = one.at(5);
  REQUIRE(thrown.status == point_status::failed);
  REQUIRE(thrown.message.find("boom 5") != std::string::npos);
  // Warm starts come from the nearest converged ancestor, never from a failure.
  for (const auto& [id, row] : one) {
    if (!row.warm_start_from) continue;
    REQUIRE(one.at(*row.warm_start_from).status == point_status::converged);
    bool ancestor = false;
    for (auto p = plan.parent(id); p >= 0; p = plan.parent(p)) ancestor = ancestor || p == *row.warm_start_from;
    REQUIRE(ancestor);
  }
}

TEST_CASE("runner: shards and resumed runs reproduce the full run", "[unit]") {
  const sweep_grid grid({10, 9});
  const continuation_plan plan(grid);
  const auto full = run_fake(plan, {0, grid.size()}, 2);
  std::map<std::int64_t, point_row> merged;
  for (int k = 1; k <= 3; ++k) {
    const auto shard = run_fake(plan, shard_range(grid.size(), k, 3), 2);
    for (const auto& [id, row] : shard) REQUIRE(merged.emplace(id, row).second);
  }
  require_same_rows(values_of(full), values_of(merged));

  // Resume: keep every third row, solve the rest.
  std::vector<point_row> known;
  for (const auto& [id, row] : full)
    if (id % 3 == 0) known.push_back(row);
  int solves = 0;
  auto rest = run_fake(plan, {0, grid.size()}, 2, known, nullptr, &solves);
  REQUIRE(solves == static_cast<int>(grid.size()) - static_cast<int>(known.size()));
  for (const auto& row : known) rest[row.point_id] = row;
  require_same_rows(values_of(full), values_of(rest));
}

TEST_CASE("runner stops between points when asked", "[unit]") {
  const sweep_grid grid({4, 5});
  const continuation_plan plan(grid);
  std::atomic<bool> stop{true};
  REQUIRE(run_fake(plan, {0, grid.size()}, 2, {}, &stop).empty());
}

TEST_CASE("runner lowers the extrapolation's order past a kink of the solution", "[unit]") {
  // A 1-D sweep whose solution is constant up to id 17 and a parabola after (a kink at
  // 17, as where the Earth's shadow starts clipping a burn). Past the kink the cubic
  // through the parent and its ancestors extrapolates the slope change; the backtest
  // on the parent takes a lower order there, which is closer. Where every order is exact
  // (both sides away from the kink) the extrapolation is the cubic's.
  const auto solution = [](std::int64_t id) {
    const double x = static_cast<double>(id) - 17;
    return id <= 17 ? 1.0 : 1.0 + 0.05 * x + 0.001 * x * x;
  };
  const sweep_grid grid({25});
  const continuation_plan plan(grid);
  const auto run = [&](int threads) {
    std::map<std::int64_t, costate_guess> guesses;
    std::mutex guesses_mutex;
    sweep_runner runner(plan, {0, grid.size()});
    runner_callbacks callbacks;
    callbacks.solve = [&](std::int64_t id, const std::optional<costate_guess>& guess) {
      if (guess) {
        const std::lock_guard<std::mutex> lock(guesses_mutex);
        guesses[id] = *guess;
      }
      solve_result r;
      r.status = solve_status::converged;
      r.burn_arcs = 2;
      r.switch_times_s = {1.0, 2.0};
      r.lambda0 = vec6::Constant(solution(id));
      r.lambda_m0 = 1.0;
      r.delta_v_mps = solution(id);
      return r;
    };
    runner_options options;
    options.threads = threads;
    runner.run(callbacks, options);
    return guesses;
  };
  const auto guesses = run(1);
  // The cubic through the parent and its three ancestors, on the right of the root (12).
  const auto cubic = [&](std::int64_t id) {
    return 4 * solution(id - 1) - 6 * solution(id - 2) + 4 * solution(id - 3) - solution(id - 4);
  };
  for (std::int64_t id = 17; id < 25; ++id) {
    INFO("point " << id);
    const double guess_error = std::abs(guesses.at(id).lambda0[0] - solution(id));
    const double cubic_error = std::abs(cubic(id) - solution(id));
    if (id == 19 || id == 20 || id == 21) {
      // Past the kink: order 1 (2 g1 - g2) at 19 and 20, closer than the cubic by more
      // than 10x; at 21 order 2 (the backtest on 20 found the cubic through 16 off),
      // exact on the parabola, as the cubic through 17 is.
      if (id < 21) {
        REQUIRE(guesses.at(id).lambda0[0] == Approx(2 * solution(id - 1) - solution(id - 2)).epsilon(1e-14));
        REQUIRE(guess_error < 0.1 * cubic_error);
      } else {
        REQUIRE(guess_error <= 2e-15);
      }
      // and the cubic kept behind the parent, as the last start before the structure
      REQUIRE(guesses.at(id).fallback_starts.size() == 2);
      REQUIRE(guesses.at(id).fallback_starts[1].first[0] == Approx(cubic(id)).epsilon(1e-14));
    } else {
      // The parabola (and the constant) is extrapolated exactly by orders 2 and 3 (2e-15: rounding of the sums).
      REQUIRE(guess_error <= (id == 18 ? cubic_error + 2e-15 : 2e-15));
    }
  }
  // Ancestors only: the same guesses on two threads.
  const auto two = run(2);
  REQUIRE(two.size() == guesses.size());
  for (const auto& [id, g] : guesses) {
    REQUIRE(two.at(id).lambda0 == g.lambda0);
    REQUIRE(two.at(id).fallback_starts.size() == g.fallback_starts.size());
  }
}

TEST_CASE("runner frees costates after use: the warm starts of the keep-everything runner", "[unit]") {
  // The fake solve's result depends on the guess it gets (and so on the whole chain of
  // extrapolations behind it); a costate freed too early would throw in the runner
  // (a missing seed is never papered over), one read from the wrong point would show
  // in delta_v.
  const auto check = [](const std::vector<std::size_t>& sizes, const auto& golden) {
    const sweep_grid grid(sizes);
    const continuation_plan plan(grid);
    const auto compare = [&](const std::map<std::int64_t, point_row>& rows) {
      REQUIRE(rows.size() == std::size(golden));
      for (const auto& g : golden) {
        INFO("point " << g.point_id);
        const auto& row = rows.at(g.point_id);
        REQUIRE(row.warm_start_from.value_or(-1) == g.warm_start_from);  // -1: the golden list's cold start
        REQUIRE(same_value(row.delta_v_mps.value_or(NAN), g.delta_v_mps));
      }
    };
    for (int threads : {1, 2, 3}) {
      run_outcome outcome;
      compare(run_fake(plan, {0, grid.size()}, threads, {}, nullptr, nullptr, &outcome));
      REQUIRE(outcome.costates_held_max > 0);
      REQUIRE(outcome.costates_held_max < grid.size());
    }
    // Resumed (every third row known, seeds read back) and sharded runs.
    const auto full = run_fake(plan, {0, grid.size()}, 2);
    std::vector<point_row> known;
    for (const auto& [id, row] : full)
      if (id % 3 == 1) known.push_back(row);
    auto rest = run_fake(plan, {0, grid.size()}, 2, known);
    for (const auto& row : known) rest[row.point_id] = row;
    compare(rest);
    std::map<std::int64_t, point_row> merged;
    for (int k = 1; k <= 4; ++k)
      for (const auto& [id, row] : run_fake(plan, shard_range(grid.size(), k, 4), 2)) merged[id] = row;
    compare(merged);
  };
  check({9, 12}, roeopt::test::golden_9x12);
  check({5, 4, 6}, roeopt::test::golden_5x4x6);
}

TEST_CASE("runner holds the costates of about a grid line per thread, not of the grid", "[unit]") {
  // Every point converges with burns (the most costates to hold): a 2-D map holds the
  // spine (n) and the half-line each thread is growing (< n / 2 + 1 each).
  const std::size_t n = 61;
  const sweep_grid grid({n, n});
  const continuation_plan plan(grid);
  for (int threads : {1, 2}) {
    sweep_runner runner(plan, {0, grid.size()});
    runner_callbacks callbacks;
    callbacks.solve = [](std::int64_t id, const std::optional<costate_guess>&) {
      solve_result r;
      r.status = solve_status::converged;
      r.burn_arcs = 1;
      r.lambda0 = vec6::Constant(static_cast<double>(id));
      r.lambda_m0 = 1.0;
      return r;
    };
    runner_options options;
    options.threads = threads;
    const auto outcome = runner.run(callbacks, options);
    REQUIRE(outcome.counts.done == grid.size());
    INFO(threads << " threads: " << outcome.costates_held_max << " costates held at most");
    REQUIRE(outcome.costates_held_max <=
            static_cast<std::int64_t>(n + static_cast<std::size_t>(threads) * (n / 2 + 1)));
  }
}

TEST_CASE("runner: only the seeds a resumed run reads are asked for, and a missing one is refused", "[unit]") {
  const sweep_grid grid({7, 9});
  const continuation_plan plan(grid);
  const auto full = run_fake(plan, {0, grid.size()}, 1);
  // One point left to solve: its seeds are among its usable ancestors.
  const std::int64_t missing = grid.id_of({6, 8});
  std::set<std::int64_t> ancestors;
  for (auto p = plan.parent(missing); p >= 0; p = plan.parent(p)) ancestors.insert(p);
  sweep_runner runner(plan, {0, grid.size()});
  for (const auto& [id, row] : full)
    if (id != missing) runner.add_known(row);
  const auto seeds = runner.seeds_needed();
  REQUIRE(!seeds.empty());
  for (const auto id : seeds) {
    REQUIRE(ancestors.count(id) == 1);
    REQUIRE(usable_for_warm_start(full.at(id)));
  }
  REQUIRE_THROWS_AS(runner.add_seed(full.at(missing)), std::invalid_argument);  // not known
  runner_callbacks callbacks;
  callbacks.solve = fake_solve;
  REQUIRE_THROWS_AS(runner.run(callbacks, {}), std::logic_error);  // no seed given
  for (const auto id : seeds) runner.add_seed(full.at(id));
  std::vector<point_row> recorded;
  callbacks.record = [&](const point_row& row) { recorded.push_back(row); };
  const auto outcome = runner.run(callbacks, {});
  REQUIRE(recorded.size() == 1);
  require_same_rows({full.at(missing)}, recorded);
  REQUIRE(outcome.costates_held_max <= static_cast<std::int64_t>(seeds.size()) + 1);
}

TEST_CASE("sweep file: linspace values are the decimals they stand for, ends exact", "[unit]") {
  const auto dir = sweep_dir("linspace");
  const auto values = [&dir](const std::string& spec) {
    return parse_sweep("base: base.yaml\naxes:\n  - name: delta_a_m\n    linspace: " + spec + "\n",
                       (dir / "s.yaml").string())
        .dimensions[0]
        .parameters[0]
        .values;
  };
  // -100 .. 100 in 21: tens (start + i/(n-1) (stop - start) gave 10.000000000000014).
  std::vector<double> tens;
  for (int i = -10; i <= 10; ++i) tens.push_back(10.0 * i);
  CHECK(values("{start: -100, stop: 100, num: 21}") == tens);
  // Tenths and hundredths: the nearest double to each decimal, as the literal is.
  const auto tenths = values("{start: 0, stop: 1, num: 11}");
  CHECK(tenths[3] == 0.3);
  CHECK(tenths[7] == 0.7);
  CHECK(values("{start: 0.1, stop: 0.2, num: 3}") == std::vector<double>{0.1, 0.15, 0.2});
  CHECK(values("{start: -14000, stop: 14000, num: 21}")[13] == 4200);
  // Not decimal steps (thirds): start + (stop - start) i / (n - 1), ends exact.
  const auto thirds = values("{start: 0, stop: 1, num: 4}");
  CHECK(thirds[1] == 1.0 / 3);
  CHECK(thirds[2] == 2.0 / 3);
  CHECK(thirds.back() == 1.0);
}

TEST_CASE("sweep file: axes, linspace, logspace, zip and shortcuts", "[unit]") {
  const auto dir = sweep_dir("good");
  const std::string text = R"(base: base.yaml
description: test
axes:
  - name: delta_a_m
    values: [-100, 0, 100]
  - name: delta_dlambda_m
    linspace: {start: -1000, stop: 1000, num: 5}
  - zip:
      - name: deputy.thrust_N
        logspace: {start: 0.01, stop: 1, num: 3}
      - name: solver.max_iterations
        values: [50, 60, 70]
output: out/map.h5
)";
  write_text(dir / "s.yaml", text);
  const auto sweep = load_sweep_file((dir / "s.yaml").string());
  REQUIRE(sweep.shape() == std::vector<std::size_t>{3, 5, 3});
  REQUIRE(sweep.size() == 45);
  REQUIRE(sweep.output_path == (dir / "out/map.h5").lexically_normal().string());
  const auto& lin = sweep.dimensions[1].parameters[0].values;
  REQUIRE(lin == std::vector<double>{-1000, -500, 0, 500, 1000});
  const auto& log = sweep.dimensions[2].parameters[0].values;
  REQUIRE(log.front() == 0.01);
  REQUIRE(log[1] == Approx(0.1).epsilon(1e-14));
  REQUIRE(log.back() == 1.0);
  REQUIRE(sweep.dimensions[2].parameters[0].units == "N");
  REQUIRE(sweep.hash.size() == 16);

  sweep_expander expander(sweep);
  // Point (da = 100, D = 500, thrust 0.1 N, 60 iterations).
  const auto id = sweep_grid(sweep.shape()).id_of({2, 3, 1});
  const auto config = expander.point_config(id);
  REQUIRE(config.problem.roe_initial_m[0] == 100);
  REQUIRE(config.problem.roe_final_m[0] == 100);
  REQUIRE(config.problem.roe_final_m[1] == 0 + 500);
  REQUIRE(config.problem.thrust_N == Approx(0.1).epsilon(1e-14));
  REQUIRE(config.solver.max_iterations == 60);

  // The sweep builds each point's config twice (validation, then at its solve) from a
  // pool of parsed bases, from several threads: every build must give the same config.
  std::vector<std::string> first;
  for (std::int64_t p = 0; p < sweep.size(); ++p) first.push_back(expander.point_config(p).resolved_yaml);
  REQUIRE(first[static_cast<std::size_t>(id)] == config.resolved_yaml);
  std::vector<std::string> again[2];
  {
    std::vector<std::thread> threads;
    for (int t = 0; t < 2; ++t)
      threads.emplace_back([&, t] {
        for (std::int64_t p = sweep.size(); p-- > 0;) again[t].push_back(expander.point_config(p).resolved_yaml);
      });
    for (auto& thread : threads) thread.join();
  }
  for (const auto& built : again) {
    REQUIRE(built.size() == first.size());
    REQUIRE(std::equal(built.rbegin(), built.rend(), first.begin()));
  }
  sweep_expander fresh(sweep);  // an empty pool: parsed anew
  REQUIRE(fresh.point_config(id).resolved_yaml == config.resolved_yaml);

  // A changed base or axis changes the hash; the output path does not.
  auto moved = text;
  moved.replace(moved.find("out/map.h5"), 10, "other.h5");
  REQUIRE(parse_sweep(moved, (dir / "s.yaml").string()).hash == sweep.hash);
  auto changed = text;
  changed.replace(changed.find("num: 5"), 6, "num: 6");
  REQUIRE(parse_sweep(changed, (dir / "s.yaml").string()).hash != sweep.hash);
}

TEST_CASE("sweep file: strict validation names file, line, key and rule", "[unit]") {
  const auto check = [](const std::string& text, const std::vector<std::string>& parts) {
    const auto message = config_error_text(text);
    INFO(message);
    REQUIRE(!message.empty());
    for (const auto& part : parts) REQUIRE(message.find(part) != std::string::npos);
  };
  check("base: base.yaml\naxes:\n  - name: delta_a_m\n    valuse: [1]\n",
        {"s.yaml:4", "valuse", "unknown key in 'axes[0]'; did you mean 'values'?"});
  check("base: base.yaml\naxis:\n  - name: delta_a_m\n    values: [1]\n",
        {"s.yaml:2", "unknown key in the sweep file; did you mean 'axes'?"});
  check("base: base.yaml\naxes:\n  - name: delta_a_m\n    values: [1]\n    linspace: {start: 0, stop: 1, num: 2}\n",
        {"exactly one"});
  check("base: base.yaml\naxes:\n  - name: delta_a_m\n", {"exactly one"});
  check("base: base.yaml\naxes:\n  - name: delta_a_m\n    linspace: {start: 0, stop: 1, num: 1}\n", {"num", ">= 2"});
  check("base: base.yaml\naxes:\n  - name: delta_a_m\n    linspace: {start: 0, stop: 1, num: 2.5}\n",
        {"must be an integer (got 2.5)"});
  // The config's rules and wording (one yaml_reader): no quoted numbers, no "2.0" counts.
  check("base: base.yaml\naxes:\n  - name: delta_a_m\n    values: [\"1\"]\n",
        {"must be a number (got the string \"1\")"});
  check("base: base.yaml\naxes:\n  - name: delta_a_m\n    linspace: {start: 0, stop: 1, num: 2.0}\n",
        {"must be an integer (got 2.0)"});
  check("base: base.yaml\naxes:\n  - name: delta_a_m\n    linspace: [0, 1, 2]\n",
        {"must be a map of keys (got a list)"});
  check("", {"s.yaml:1", "the sweep file is empty"});
  check("base: base.yaml\naxes:\n  - name: deputy.thrust_N\n    logspace: {start: 0, stop: 1, num: 3}\n",
        {"> 0", "not exponents"});
  check("base: base.yaml\naxes:\n  - name: delta_a_m\n    values: [1, .nan]\n", {"finite"});
  check("base: base.yaml\naxes:\n  - name: delta_a_m\n    values: [1, abc]\n", {"number"});
  check("base: base.yaml\naxes:\n  - name: delta_a_m\n    values: []\n", {"non-empty"});
  check("base: base.yaml\nbase: base.yaml\naxes:\n  - name: delta_a_m\n    values: [1]\n",
        {"s.yaml:2", "key given twice (first at line 1)"});
  check("base: nothere.yaml\naxes:\n  - name: delta_a_m\n    values: [1]\n", {"nothere.yaml", "relative to the sweep"});
  check("base: base.yaml\naxes:\n  - name: delta_a_m\n    values: [1\n", {"YAML syntax"});
  check(
      "base: base.yaml\naxes:\n  - zip:\n      - name: deputy.thrust_N\n        values: [0.1, 0.2]\n"
      "      - name: deputy.mass_kg\n        values: [300]\n",
      {"same length"});
  check("base: base.yaml\naxes:\n  - name: delta_a_m\n    values: [1]\n  - name: delta_a_m\n    values: [2]\n",
        {"already sets"});
  check(
      "base: base.yaml\naxes:\n  - name: delta_a_m\n    values: [1]\n  - name: maneuver.roe_final_m[0]\n    values: "
      "[2]\n",
      {"already sets"});
  // Key paths the config does not have: named at the axis's line, before anything runs.
  check("base: base.yaml\naxes:\n  - name: delta_a_m\n    values: [1]\n  - name: deputy.thrust_n\n    values: [2]\n",
        {"s.yaml:5", "deputy.thrust_n"});
  check("base: base.yaml\naxes:\n  - name: deputy.thrust_N\n    values: [0.1, -1]\n",
        {"s.yaml:3", "point 1", "thrust_N"});
}

TEST_CASE("journal: rows survive, a torn tail is dropped, foreign files are refused", "[unit]") {
  const auto path = scratch("j.journal").string();
  const journal_header header{"0123456789abcdef", 10, 1, 2, "0.1.0", "abc"};
  {
    auto journal = sweep_journal::create(path, header);
    for (std::int64_t id = 0; id < 4; ++id) {
      const auto r = fake_solve(id + 6, std::nullopt);
      journal->append(make_row(id, r, id > 0 ? std::optional<std::int64_t>(id - 1) : std::nullopt, 0.25));
    }
  }
  auto contents = sweep_journal::read(path);
  REQUIRE(contents.header.sweep_hash == header.sweep_hash);
  REQUIRE(contents.header.total_points == 10);
  REQUIRE(contents.header.shard_count == 2);
  REQUIRE(contents.rows.size() == 4);
  REQUIRE(contents.rows[2].switch_times_s == std::vector<double>{1.0, 8.0});
  REQUIRE(contents.dropped_bytes == 0);
  // A kill in the middle of a write: the last record is cut short.
  const auto size = fs::file_size(path);
  fs::resize_file(path, size - 5);
  contents = sweep_journal::read(path);
  REQUIRE(contents.rows.size() == 3);
  REQUIRE(contents.dropped_bytes > 0);
  {
    auto journal = sweep_journal::reopen(path, contents.valid_bytes);
    journal->append(make_row(7, fake_solve(7, std::nullopt), std::nullopt, 0.0));
  }
  contents = sweep_journal::read(path);
  REQUIRE(contents.rows.size() == 4);
  REQUIRE(contents.rows.back().point_id == 7);
  REQUIRE(contents.dropped_bytes == 0);
  // A flipped byte inside the last record fails its CRC.
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(-3, std::ios::end);
    f.put('\x55');
  }
  REQUIRE(sweep_journal::read(path).rows.size() == 3);
  const auto other = scratch("not-a-journal").string();
  write_text(other, "hello world, this is not a journal");
  REQUIRE_THROWS_AS(sweep_journal::read(other), sweep_file_error);
}

TEST_CASE("sweep error kinds round-trip through their names", "[unit]") {
  for (auto kind : {sweep_error_kind::io, sweep_error_kind::corrupt, sweep_error_kind::mismatch,
                    sweep_error_kind::version_changed, sweep_error_kind::locked, sweep_error_kind::needs_resume})
    REQUIRE(to_sweep_error_kind(to_string(kind)) == kind);
  REQUIRE_THROWS_AS(to_sweep_error_kind("refusing"), std::invalid_argument);
  REQUIRE(sweep_file_error("x").kind() == sweep_error_kind::io);
}

TEST_CASE("output lock: a second lock is refused naming the lock file and the holder's PID", "[unit]") {
  const auto out = scratch("locked.h5").string();
  {
    const output_lock first(out);
    REQUIRE(first.path() == out + ".lock");
    REQUIRE(read_text(first.path()) == std::to_string(::getpid()) + "\n");
    try {
      const output_lock second(out);  // another open file description: flock refuses it
      FAIL("the second lock was granted");
    } catch (const sweep_file_error& e) {
      REQUIRE(e.kind() == sweep_error_kind::locked);
      const std::string what = e.what();
      REQUIRE(what.find(out + ".lock") != std::string::npos);
      REQUIRE(what.find("process " + std::to_string(::getpid())) != std::string::npos);
    }
  }
  REQUIRE(!fs::exists(out + ".lock"));  // removed on release
  const output_lock again(out);         // and free again
  // A stale lock file (its holder was killed) does not block.
  const auto stale = scratch("stale.h5").string();
  write_text(stale + ".lock", "999999999\n");
  const output_lock taken(stale);
  REQUIRE(read_text(stale + ".lock") == std::to_string(::getpid()) + "\n");
}

TEST_CASE("journal: after a failed write nothing more is appended, and it stays resumable", "[unit]") {
  const auto path = scratch("full.journal").string();
  const journal_header header{"0123456789abcdef", 100, 1, 1, "0.1.0", "abc"};
  auto journal = sweep_journal::create(path, header);
  for (std::int64_t id = 0; id < 3; ++id)
    journal->append(make_row(id, fake_solve(id + 6, std::nullopt), std::nullopt, 0.1));
  journal->sync();
  const auto intact = fs::file_size(path);
  // A full disk, as the process sees it: a file size limit 100 bytes above the journal
  // (SIGXFSZ ignored, so write() fails with EFBIG after writing what fits).
  struct rlimit old_limit {};
  REQUIRE(::getrlimit(RLIMIT_FSIZE, &old_limit) == 0);
  const auto old_handler = ::signal(SIGXFSZ, SIG_IGN);
  struct rlimit limit = old_limit;
  limit.rlim_cur = static_cast<rlim_t>(intact + 100);
  REQUIRE(::setrlimit(RLIMIT_FSIZE, &limit) == 0);
  auto big = make_row(3, fake_solve(9, std::nullopt), std::nullopt, 0.1);
  big.message = std::string(300, 'x');  // longer than the 100 bytes left: a torn write
  bool threw = false;
  try {
    journal->append(big);
  } catch (const sweep_file_error& e) {
    threw = true;
    REQUIRE(e.kind() == sweep_error_kind::io);
  }
  REQUIRE(::setrlimit(RLIMIT_FSIZE, &old_limit) == 0);  // the disk has space again
  ::signal(SIGXFSZ, old_handler);
  REQUIRE(threw);
  REQUIRE(journal->failed());
  REQUIRE(fs::file_size(path) == intact);  // the torn record was cut off
  // Space is back, but the journal stays closed: a row behind a torn one would be lost.
  REQUIRE_THROWS_AS(journal->append(make_row(4, fake_solve(10, std::nullopt), std::nullopt, 0.1)), sweep_file_error);
  REQUIRE_THROWS_AS(journal->sync(), sweep_file_error);
  REQUIRE(fs::file_size(path) == intact);
  journal.reset();
  const journal_reader reader(path);
  REQUIRE(reader.latest().size() == 3);
  REQUIRE(reader.dropped_bytes() == 0);
  REQUIRE(reader.header().git_commit == "abc");
  {
    auto resumed = sweep_journal::reopen(path, reader.valid_bytes());
    resumed->append(big);
  }
  REQUIRE(journal_reader(path).latest().size() == 4);
}

TEST_CASE("runner: after a record fails, the points still in flight are not recorded", "[unit]") {
  const sweep_grid grid({4, 9});
  const continuation_plan plan(grid);
  sweep_runner runner(plan, {0, grid.size()});
  std::atomic<int> records{0};
  runner_callbacks callbacks;
  callbacks.solve = [](std::int64_t id, const std::optional<costate_guess>& guess) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // the other thread is mid-solve
    return fake_solve(id, guess);
  };
  callbacks.record = [&](const point_row&) {
    if (++records == 5) throw sweep_file_error("disk full");
  };
  runner_options options;
  options.threads = 2;
  REQUIRE_THROWS_WITH(runner.run(callbacks, options), "disk full");
  REQUIRE(records.load() == 5);
}

namespace {

std::uint32_t test_crc32(const std::string& data) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (unsigned char byte : data) {
    c ^= byte;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
  }
  return c ^ 0xFFFFFFFFu;
}

template <class T>
void put(std::string& out, T value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof value);
}

void put_string(std::string& out, const std::string& text, std::uint32_t claimed) {
  put(out, claimed);
  out += text;
}

// [length][CRC][payload]: a record any reader accepts as intact.
std::string framed(const std::string& payload) {
  std::string out;
  put(out, static_cast<std::uint32_t>(payload.size()));
  put(out, test_crc32(payload));
  return out + payload;
}

std::string header_payload(std::int64_t total, std::int32_t k, std::int32_t n, std::uint32_t hash_length = 16) {
  std::string p = "H";
  put_string(p, "0123456789abcdef", hash_length);
  put(p, total);
  put(p, k);
  put(p, n);
  put_string(p, "0.1.0", 5);
  put_string(p, "abc", 3);
  return p;
}

// The coded and counted fields of a row record, as stored (io/row_codes.hpp).
struct stored_codes {
  std::int8_t status = 0;  // converged
  std::int32_t burn_arcs = 1;
  std::int8_t thrust_on_at_start = 1;
  std::int64_t warm_start_from = -1;  // cold
  std::int8_t warm_start_kind = 0;
  std::int8_t solve_path = 5;  // cold
  std::int32_t truth_refine_iterations = 2;
};

// A row record as encode_row lays it out, with the message and switch counts as given.
std::string row_payload(std::int64_t id, std::uint32_t message_length, std::uint32_t switches,
                        std::size_t switches_written, const stored_codes& codes = {}) {
  std::string p = "R";
  put(p, id);
  put(p, codes.status);
  put_string(p, "", message_length);
  for (int i = 0; i < 7; ++i) put(p, 1.0);  // delta_v .. burn_time_s, thrust_N, isp_s, payload_kg
  put(p, codes.burn_arcs);
  put(p, codes.thrust_on_at_start);
  for (int i = 0; i < 3; ++i) put(p, 1.0);
  put(p, std::int32_t{3});
  put(p, codes.warm_start_from);
  put(p, codes.warm_start_kind);
  put(p, codes.solve_path);
  put(p, 0.1);
  for (int i = 0; i < 13; ++i) put(p, 0.5);  // lambda0, lambda_m0, reach_minimiser
  put(p, switches);
  for (std::size_t i = 0; i < switches_written; ++i) put(p, 1.0 + static_cast<double>(i));
  put(p, 1.0);  // truth_terminal_error_m
  put(p, codes.truth_refine_iterations);
  put(p, 0.5);                               // truth_delta_v_change_mps
  put(p, std::int8_t{0});                    // truth_refine_termination: not_refined
  for (int i = 0; i < 3; ++i) put(p, 10.0);  // min_rn_distance_m, ei_angle_deg, path_min_rn_distance_m
  put(p, std::int8_t{-1});                   // passively_safe: no requirement
  put(p, 1.0);                               // delta_v_unconstrained_mps
  put(p, 0.0);                               // penalty_mps
  put(p, 0.75);                              // delta_v_without_eclipse_mps
  return p;
}

}  // namespace

TEST_CASE("sweep session: fresh, interrupted, finished; every refusal is a kind, not a message", "[unit]") {
  for (auto start : {resume_start::fresh, resume_start::from_journal, resume_start::from_table, resume_start::complete})
    REQUIRE(to_resume_start(to_string(start)) == start);
  const sweep_grid grid({3, 5});
  const continuation_plan plan(grid);
  const id_range all{0, grid.size()};
  const sweep_run_identity me{"00000000deadbeef", grid.size(), 1, 1, "1.2.3", "abcdef123456"};
  const auto out = (scratch("session") / "sub" / "out.h5").string();
  table_header header;
  header.sweep_hash = me.sweep_hash;
  header.total_points = grid.size();
  header.shape = {3, 5};
  header.axes = {{"a", 0, {1, 2, 3}, "m"}, {"b", 1, {1, 2, 3, 4, 5}, "m"}};
  header.sweep_yaml = "s";
  header.base_yaml = "b";
  header.roeopt_version = me.roeopt_version;
  header.git_commit = me.git_commit;
  const auto kind_of = [&](const sweep_run_identity& who, const resume_options& options) {
    try {
      const sweep_session session(out, who, all, options);
      return std::string("accepted");
    } catch (const sweep_file_error& e) {
      return std::string(to_string(e.kind()));
    }
  };
  // Runs the fake solver over the session's points: `stop_after` rows, then a stop.
  const auto run = [&](sweep_session& session, int stop_after) {
    sweep_runner runner(plan, all);
    session.seed(runner);
    std::atomic<bool> stop{false};
    std::atomic<int> recorded{0};
    runner_callbacks callbacks;
    callbacks.solve = fake_solve;
    callbacks.record = [&](const point_row& row) {
      session.journal().append(row);
      if (++recorded >= stop_after) stop = true;
    };
    runner_options options;
    options.threads = 1;
    options.stop = &stop;
    return runner.run(callbacks, options);
  };

  {
    sweep_session session(out, me, all, {});
    REQUIRE(session.start() == resume_start::fresh);
    REQUIRE(fs::exists(out + ".lock"));
    REQUIRE(kind_of(me, {true}) == "locked");  // while it runs
    REQUIRE(run(session, 6).interrupted);
    session.close_journal();
  }
  REQUIRE(!fs::exists(out + ".lock"));
  // An interrupted run's journal: only --resume continues it, only of this sweep and build.
  REQUIRE(kind_of(me, {}) == "needs_resume");
  auto other = me;
  other.sweep_hash = "1111111111111111";
  REQUIRE(kind_of(other, {true}) == "mismatch");
  other = me;
  other.shard_count = 2;
  REQUIRE(kind_of(other, {true}) == "mismatch");
  other = me;
  other.git_commit = "ffffffffffff";
  REQUIRE(kind_of(other, {true}) == "version_changed");
  {
    const sweep_session allowed(out, other, all, {true, false, true});
    REQUIRE(allowed.start() == resume_start::from_journal);
    REQUIRE(allowed.notes().size() == 1);
    REQUIRE(allowed.notes()[0].find("mixing their rows") != std::string::npos);
  }
  {
    sweep_session session(out, me, all, {true});
    REQUIRE(session.start() == resume_start::from_journal);
    const auto outcome = run(session, 1000);
    REQUIRE(!outcome.interrupted);
    REQUIRE(outcome.counts.solved_now == grid.size() - 6);
    session.finish(header);
  }
  REQUIRE(!fs::exists(journal_path_for(out)));
  REQUIRE(!fs::exists(out + ".lock"));
  const auto table = read_table(out);
  REQUIRE(table.rows.size() == 15);
  // ... equal to one uninterrupted run's rows.
  require_same_rows(table.rows, values_of(run_fake(plan, all, 1)));
  // A finished table: complete, unless failed rows are to be retried.
  REQUIRE(sweep_session(out, me, all, {true}).start() == resume_start::complete);
  REQUIRE(kind_of(other, {true}) == "accepted");  // nothing to do: no rows of this build mixed in
  REQUIRE(kind_of(other, {true, true}) == "version_changed");
  {
    sweep_session retry(out, me, all, {true, true});
    REQUIRE(retry.start() == resume_start::from_table);
    sweep_runner runner(plan, all);
    std::size_t failed = 0;
    for (const auto& row : table.rows) failed += row.status == point_status::failed;
    REQUIRE(failed > 0);
    REQUIRE(retry.seed(runner) == static_cast<std::int64_t>(table.rows.size() - failed));
  }
  // The retry's journal (the table's rows) stays for a later --resume, like any other.
  REQUIRE(journal_reader(journal_path_for(out)).latest().size() == table.rows.size());
  // A journal that does not hold the whole range is not turned into a table.
  fs::remove(out);
  fs::remove(journal_path_for(out));
  {
    sweep_session session(out, me, all, {});
    run(session, 3);
    REQUIRE_THROWS_AS(session.finish(header), sweep_file_error);
  }
  REQUIRE(fs::exists(journal_path_for(out)));
  REQUIRE(!fs::exists(out));
}

TEST_CASE("journal: hostile length fields and headers are refused before anything is allocated", "[unit]") {
  const std::string magic = "RSJRNL03";
  const auto journal_of = [&](const std::string& name, const std::string& body) {
    const auto path = scratch(name).string();
    std::ofstream(path, std::ios::binary) << magic << body;
    return path;
  };
  const auto good_header = framed(header_payload(10, 1, 1));
  // The decoder itself is sound: a well-formed journal of these records reads.
  REQUIRE(journal_reader(journal_of("ok.journal", good_header + framed(row_payload(3, 0, 2, 2)))).latest().size() == 1);
  {
    // -1 in a count or flag is a missing value; a warm_start_from of 2 is a point.
    stored_codes missing;
    missing.burn_arcs = missing.thrust_on_at_start = -1;
    missing.truth_refine_iterations = -1;
    missing.warm_start_from = 2;
    const auto rows =
        sweep_journal::read(journal_of("missing.journal", good_header + framed(row_payload(3, 0, 0, 0, missing)))).rows;
    REQUIRE(rows.size() == 1);
    CHECK(!rows[0].burn_arcs);
    CHECK(!rows[0].thrust_on_at_start);
    CHECK(!rows[0].truth_refine_iterations);
    CHECK(rows[0].warm_start_from == 2);
    CHECK(rows[0].solve_path == solve_path::cold);
  }
  const auto with = [](auto field, auto value) {
    stored_codes codes;
    codes.*field = value;
    return codes;
  };
  // Each refused with the rule the table reader gives too (io/row_fields.cpp).
  const std::vector<std::pair<std::string, stored_codes>> bad_codes{
      {"unknown status code", with(&stored_codes::status, std::int8_t{3})},
      {"negative burn_arcs other than -1 (missing)", with(&stored_codes::burn_arcs, std::int32_t{-2})},
      {"thrust_on_at_start other than 1, 0, -1", with(&stored_codes::thrust_on_at_start, std::int8_t{2})},
      {"negative warm_start_from other than -1 (missing)", with(&stored_codes::warm_start_from, std::int64_t{-3})},
      {"unknown warm_start_kind code", with(&stored_codes::warm_start_kind, std::int8_t{4})},
      {"unknown solve_path code", with(&stored_codes::solve_path, std::int8_t{12})},
      {"negative truth_refine_iterations other than -1 (missing)",
       with(&stored_codes::truth_refine_iterations, std::int32_t{-2})},
  };
  for (const auto& [rule, codes] : bad_codes) {
    INFO(rule);
    const auto path = journal_of("bad-code.journal", good_header + framed(row_payload(3, 0, 0, 0, codes)));
    REQUIRE_THROWS_WITH(sweep_journal::read(path), Catch::Contains("journal row: " + rule));
  }
  const std::vector<std::pair<std::string, std::string>> hostile{
      {"hash length 2^32-1", framed(header_payload(10, 1, 1, 0xFFFFFFFFu))},
      {"a grid of 2^62 points", framed(header_payload(std::int64_t{1} << 62, 1, 1))},
      {"no points", framed(header_payload(0, 1, 1))},
      {"shard 5/2", framed(header_payload(10, 5, 2))},
      {"shard 0/0", framed(header_payload(10, 0, 0))},
      {"message length 2^32-1", good_header + framed(row_payload(3, 0xFFFFFFFFu, 0, 0))},
      {"2^32-1 switch times", good_header + framed(row_payload(3, 0, 0xFFFFFFFFu, 3))},
      {"more switch times than the bound", good_header + framed(row_payload(3, 0, 5000, 5000))},
      {"a point id beyond the grid", good_header + framed(row_payload(10, 0, 0, 0))},
      {"a negative point id", good_header + framed(row_payload(-5, 0, 0, 0))},
  };
  for (const auto& [what, body] : hostile) {
    INFO(what);
    const auto path = journal_of("hostile.journal", body);
    try {
      const journal_reader reader(path);
      FAIL("accepted");
    } catch (const sweep_file_error& e) {
      REQUIRE(std::string(e.what()).find(path) != std::string::npos);
    }
    REQUIRE_THROWS_AS(sweep_journal::read(path), sweep_file_error);
  }
  // A length field past the end of the file is a torn tail, dropped, not read.
  std::string torn = good_header;
  put(torn, std::uint32_t{60u << 20});
  put(torn, std::uint32_t{0});
  const journal_reader reader(journal_of("torn.journal", torn + "short"));
  REQUIRE(reader.latest().empty());
  REQUIRE(reader.dropped_bytes() == 13);
}

TEST_CASE("sweep table: hostile attributes and shapes are refused, never allocated", "[unit]") {
  // A small valid table, then variants of it written field by field.
  const auto write_variant = [](const std::string& name, const std::map<std::string, std::string>& text_attrs,
                                const std::map<std::string, double>& number_attrs, std::size_t id_rows) {
    const auto path = scratch(name).string();
    hdf5_writer out(path);
    out.create_rows("/points/point_id", hdf5_writer::element_type::int64, {id_rows}, "1");
    if (id_rows <= 6) out.write_rows("/points/point_id", 0, std::vector<std::int64_t>(id_rows, 0));
    out.write_doubles("/axes/a", {1, 2}, "m");
    out.set_attribute("/axes/a", "dimension", std::int64_t{0});
    out.set_attribute("/axes/a", "position", std::int64_t{0});
    out.write_string("/config/sweep_yaml", "x");
    out.write_string("/config/base_yaml", "y");
    std::map<std::string, std::string> texts{{"sweep_hash", "h"},         {"grid_shape", "2x3"}, {"created_utc", "now"},
                                             {"roeopt_version", "0.1.0"}, {"git_commit", "abc"}, {"shard", "1/1"}};
    std::map<std::string, double> numbers{{"schema_version", 4}, {"total_points", 6}, {"threads", 1}};
    for (const auto& [k, v] : text_attrs) texts[k] = v;
    for (const auto& [k, v] : number_attrs) numbers[k] = v;
    for (const auto& [k, v] : texts) out.set_attribute("/", k, v);
    for (const auto& [k, v] : numbers) out.set_attribute("/", k, v);
    out.commit();
    return path;
  };
  const std::vector<std::string> hostile{
      write_variant("nan-total.h5", {}, {{"total_points", NAN}}, 6),
      write_variant("huge-total.h5", {}, {{"total_points", 1e300}}, 6),
      write_variant("huge-threads.h5", {}, {{"threads", -1e300}}, 6),
      write_variant("overflow-shape.h5", {{"grid_shape", "18446744073709551615x2"}}, {}, 6),
      write_variant("negative-shape.h5", {{"grid_shape", "-1x-6"}}, {}, 6),
      write_variant("shard.h5", {{"shard", "99999999999/1"}}, {}, 6),
      // 10^10 rows declared, none written: a 10 KB file whose column would be 80 GB.
      write_variant("huge-column.h5", {}, {}, 10'000'000'000ULL),
  };
  for (const auto& path : hostile) {
    INFO(path);
    REQUIRE(fs::file_size(path) < 100'000);
    try {
      read_table(path);
      FAIL("accepted");
    } catch (const sweep_file_error& e) {
      REQUIRE(std::string(e.what()).find(path) != std::string::npos);
    }
  }
  // The reader itself refuses to allocate what the file cannot hold.
  const hdf5_reader in(hostile.back());
  REQUIRE_THROWS_WITH(in.read_integers("/points/point_id"), Catch::Contains("more than a file of"));
}

TEST_CASE("sweep table: round trip, foreign and corrupt files, merge checks", "[unit]") {
  sweep_table table;
  table.header.sweep_hash = "00000000deadbeef";
  table.header.total_points = 6;
  table.header.shape = {2, 3};
  table.header.axes = {{"delta_a_m", 0, {0, 100}, "m"}, {"delta_dlambda_m", 1, {0, 1000, 30000}, "m"}};
  table.header.sweep_yaml = "axes: []\n";
  table.header.base_yaml = base_yaml;
  table.header.threads = 2;
  for (std::int64_t id = 0; id < 6; ++id)
    table.rows.push_back(make_row(id, fake_solve(id + 6, std::nullopt), std::nullopt, 0.5));
  for (std::int64_t id = 0; id < 6; ++id) {  // the power columns, so that the round trip carries them
    table.rows[static_cast<std::size_t>(id)].thrust_N = 0.01 * static_cast<double>(id + 1);
    table.rows[static_cast<std::size_t>(id)].isp_s = 1000.0 + static_cast<double>(id);
    table.rows[static_cast<std::size_t>(id)].payload_kg = 340.0 + static_cast<double>(id);
    table.rows[static_cast<std::size_t>(id)].delta_v_without_eclipse_mps = 0.3 + 0.01 * static_cast<double>(id);
  }
  const auto path = scratch("t.h5").string();
  write_table(path, table);
  const auto back = read_table(path);
  require_same_rows(table.rows, back.rows);
  REQUIRE(back.header.shape == table.header.shape);
  REQUIRE(back.header.axes.size() == 2);
  REQUIRE(back.header.axes[1].values == table.header.axes[1].values);
  REQUIRE(back.header.base_yaml == base_yaml);

  // A schema_version 3 table (before thrust_N, isp_s and payload_kg) is still read, those
  // columns missing: the same file without them, made by h5py.
  const auto v3 = scratch("v3.h5").string();
  const std::string strip = "/usr/bin/python3 -c \"import h5py, shutil; shutil.copy('" + path + "', '" + v3 +
                            "'); f = h5py.File('" + v3 +
                            "', 'r+'); f.attrs['schema_version'] = 3.0; "
                            "[f['points'].__delitem__(c) for c in ('thrust_N', 'isp_s', 'payload_kg')]\"";
  if (std::system("/usr/bin/python3 -c 'import h5py' 2>/dev/null") == 0) {
    REQUIRE(std::system(strip.c_str()) == 0);
    const auto old = read_table(v3);
    REQUIRE(old.rows.size() == table.rows.size());
    REQUIRE(back.rows[0].isp_s == std::optional<double>(1000.0));  // the v4 file has them
    for (std::size_t i = 0; i < old.rows.size(); ++i) {
      CHECK_FALSE(old.rows[i].thrust_N);
      CHECK_FALSE(old.rows[i].isp_s);
      CHECK_FALSE(old.rows[i].payload_kg);
      CHECK(old.rows[i].delta_v_mps == table.rows[i].delta_v_mps);
    }
    // A schema_version 4 table (before delta_v_without_eclipse_mps) likewise.
    const auto v4 = scratch("v4.h5").string();
    const std::string strip4 = "/usr/bin/python3 -c \"import h5py, shutil; shutil.copy('" + path + "', '" + v4 +
                               "'); f = h5py.File('" + v4 +
                               "', 'r+'); f.attrs['schema_version'] = 4.0; "
                               "f['points'].__delitem__('delta_v_without_eclipse_mps')\"";
    REQUIRE(std::system(strip4.c_str()) == 0);
    const auto older = read_table(v4);
    REQUIRE(back.rows[0].delta_v_without_eclipse_mps == std::optional<double>(0.3));  // the v5 file has it
    for (std::size_t i = 0; i < older.rows.size(); ++i) {
      CHECK_FALSE(older.rows[i].delta_v_without_eclipse_mps);
      CHECK(older.rows[i].isp_s == table.rows[i].isp_s);
    }
  }

  const auto foreign_path = scratch("foreign.h5").string();
  {
    hdf5_writer foreign(foreign_path);
    foreign.write_doubles("/data", {1, 2, 3}, "m");
    foreign.commit();
  }
  REQUIRE_THROWS_WITH(read_table(foreign_path), Catch::Contains("not a roeopt sweep table"));
  const auto text_file = scratch("text.h5").string();
  write_text(text_file, "not hdf5 at all\n");
  REQUIRE_THROWS_AS(read_table(text_file), sweep_file_error);
  const auto truncated = scratch("truncated.h5").string();
  fs::copy_file(path, truncated);
  fs::resize_file(truncated, fs::file_size(path) / 2);
  REQUIRE_THROWS_AS(read_table(truncated), sweep_file_error);

  // Shards: a point twice or a point missing is refused.
  sweep_table first = table, second = table;
  first.rows.resize(3);
  second.rows.erase(second.rows.begin(), second.rows.begin() + 3);
  first.header.shard_count = second.header.shard_count = 2;
  second.header.shard_index = 2;
  const auto a = scratch("a.h5").string(), b = scratch("b.h5").string();
  write_table(a, first);
  write_table(b, second);
  require_same_rows(merge_tables({a, b}).rows, table.rows);
  REQUIRE_THROWS_WITH(merge_tables({a}), Catch::Contains("missing"));
  REQUIRE_THROWS_WITH(merge_tables({a, b, a}), Catch::Contains("appears in both"));
  sweep_table stranger = second;
  stranger.header.sweep_hash = "1111111111111111";
  const auto c = scratch("c.h5").string();
  write_table(c, stranger);
  REQUIRE_THROWS_WITH(merge_tables({a, c}), Catch::Contains("different sweep"));
}

TEST_CASE("sweep table: a code or missing value outside the format is refused, naming column and row", "[unit]") {
  sweep_table table;
  table.header.sweep_hash = "00000000deadbeef";
  table.header.total_points = 3;
  table.header.shape = {3};
  table.header.axes = {{"delta_a_m", 0, {0, 100, 200}, "m"}};
  table.header.sweep_yaml = "axes: []\n";
  table.header.base_yaml = base_yaml;
  for (std::int64_t id = 0; id < 3; ++id)
    table.rows.push_back(make_row(id, fake_solve(id + 6, std::nullopt), std::nullopt, 0.5));
  const auto good = scratch("codes.h5");
  write_table(good.string(), table);
  REQUIRE(fs::exists("/usr/bin/python3"));  // the table is edited with Debian's h5py
  for (const auto& [column, value, rule] : std::vector<std::tuple<std::string, int, std::string>>{
           {"status", 3, "unknown status code"},
           {"burn_arcs", -2, "negative burn_arcs other than -1 (missing)"},
           {"thrust_on_at_start", 2, "thrust_on_at_start other than 1, 0, -1"},
           {"warm_start_from", -3, "negative warm_start_from other than -1 (missing)"},
           {"warm_start_kind", 4, "unknown warm_start_kind code"},
           {"solve_path", 12, "unknown solve_path code"},
           {"truth_refine_iterations", -2, "negative truth_refine_iterations other than -1 (missing)"},
           {"iterations", -3, "negative iterations"}}) {
    INFO(column << " = " << value);
    const auto bad = scratch("bad-code.h5");
    fs::copy_file(good, bad, fs::copy_options::overwrite_existing);
    const std::string edit = "/usr/bin/python3 -c \"import h5py; f = h5py.File('" + bad.string() +
                             "', 'r+'); f['points/" + column + "'][1] = " + std::to_string(value) + "\"";
    REQUIRE(std::system(edit.c_str()) == 0);
    REQUIRE_THROWS_WITH(read_table(bad.string()), Catch::Contains(rule + " at row 1") && Catch::Contains(bad.string()));
  }
  // A foreign file may store an int32 column as int64: a value beyond int32 is refused,
  // not wrapped (2^32 + 1 would read as 1).
  for (const char* column : {"burn_arcs", "iterations", "truth_refine_iterations"}) {
    INFO(column);
    const auto bad = scratch("wide-int.h5");
    fs::copy_file(good, bad, fs::copy_options::overwrite_existing);
    const std::string edit = "/usr/bin/python3 -c \"import h5py; f = h5py.File('" + bad.string() +
                             "', 'r+'); c = 'points/" + column +
                             "'; a = f[c][()].astype('i8'); a[1] = 2**32 + 1; del f[c]; f[c] = a\"";
    REQUIRE(std::system(edit.c_str()) == 0);
    REQUIRE_THROWS_WITH(read_table(bad.string()),
                        Catch::Contains(std::string(column) + " of 4294967297 is beyond its type at row 1"));
  }
}

namespace {

// require_same_rows plus the columns it leaves out: a table written twice from the
// same rows must agree in every one.
void require_identical_rows(const std::vector<point_row>& a, const std::vector<point_row>& b) {
  require_same_rows(a, b);
  for (std::size_t r = 0; r < a.size(); ++r) {
    INFO("row " << r << " point " << a[r].point_id);
    REQUIRE(same_value(a[r].solve_time_s, b[r].solve_time_s));
    for (std::size_t i = 0; i < 6; ++i) REQUIRE(same_value(a[r].reach_minimiser[i], b[r].reach_minimiser[i]));
  }
}

// Every /points dataset of two table files, element by element (NaN equals NaN).
void require_same_points_datasets(const std::string& a_path, const std::string& b_path) {
  const hdf5_reader a(a_path), b(b_path);
  const auto names = a.list("/points");
  REQUIRE(names == b.list("/points"));
  for (const auto& name : names) {
    const std::string dataset = "/points/" + name;
    INFO(dataset);
    REQUIRE(a.shape(dataset) == b.shape(dataset));
    REQUIRE(a.string_attribute(dataset, "units") == b.string_attribute(dataset, "units"));
    if (name == "message") {
      REQUIRE(a.read_strings(dataset) == b.read_strings(dataset));
      continue;
    }
    const auto x = a.read_doubles(dataset), y = b.read_doubles(dataset);
    REQUIRE(x.size() == y.size());
    std::size_t first_difference = 0;
    while (first_difference < x.size() && same_value(x[first_difference], y[first_difference])) ++first_difference;
    INFO("element " << first_difference);
    REQUIRE(first_difference == x.size());
  }
}

// A varied row for point `id`: every status, messages, 0 to 5 switch times.
point_row table_row(std::int64_t id) {
  point_row row;
  try {
    const auto from = id > 0 ? std::optional<std::int64_t>(id - 1) : std::nullopt;
    row = make_row(id, fake_solve(id, std::nullopt), from, 1e-3 * static_cast<double>(id));
  } catch (const std::runtime_error& e) {
    row = failed_row(id, e.what(), std::nullopt, 0.5);
  }
  row.reach_minimiser = {0.5, -1.0, static_cast<double>(id), 0, 0, 2.0};
  if (row.status == point_status::converged && id % 17 == 0)
    row.switch_times_s.assign(static_cast<std::size_t>(id % 6), 0.25 * static_cast<double>(id));
  return row;
}

}  // namespace

TEST_CASE("sweep table streamed from a journal equals write_table of its latest rows, sorted", "[unit]") {
  // 100 x 90 points: three blocks of rows, and N x 6 columns whose 682-row chunks
  // straddle the block boundaries.
  table_header header;
  header.sweep_hash = "0123456789abcdef";
  header.shape = {100, 90};
  header.total_points = 9000;
  std::vector<double> first_axis(100), second_axis(90), zipped(90);
  for (std::size_t i = 0; i < first_axis.size(); ++i) first_axis[i] = -200.0 + 4.0 * static_cast<double>(i);
  for (std::size_t i = 0; i < second_axis.size(); ++i) {
    second_axis[i] = 100.0 * static_cast<double>(i);
    zipped[i] = 0.01 + 0.001 * static_cast<double>(i);
  }
  header.axes = {
      {"delta_a_m", 0, first_axis, "m"}, {"delta_dlambda_m", 1, second_axis, "m"}, {"deputy.thrust_N", 1, zipped, "N"}};
  header.sweep_yaml = "axes: []\n";
  header.base_yaml = base_yaml;
  header.threads = 2;
  header.created_utc = "2026-01-01T00:00:00Z";  // the same in both files

  // The journal of a run on 2 threads, resumed with --retry-failed: rows out of id order,
  // and failed rows first recorded with more switch times than any final row (so a
  // writer that sizes switch_times_s by every record, or keeps the first row of an id,
  // gives another table), then replaced, some twice.
  std::vector<std::int64_t> order(static_cast<std::size_t>(header.total_points));
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<std::int64_t>(i);
  std::mt19937 shuffle_seed(12345);
  std::shuffle(order.begin(), order.end(), shuffle_seed);
  const auto path = scratch("streamed.journal").string();
  std::vector<point_row> latest(order.size());
  std::size_t replaced = 0;
  {
    auto journal = sweep_journal::create(path, {header.sweep_hash, header.total_points, 1, 1, "0.1.0"});
    std::vector<std::int64_t> retried;
    for (const auto id : order) {
      auto row = table_row(id);
      if (row.status == point_status::failed) {
        auto first_try = row;
        first_try.message = "first try";
        first_try.switch_times_s.assign(9, 1.0);
        journal->append(first_try);
        retried.push_back(id);
      } else {
        journal->append(row);
      }
      latest[static_cast<std::size_t>(id)] = row;
    }
    for (std::size_t k = 0; k < retried.size(); ++k) {
      const auto id = retried[k];
      auto& row = latest[static_cast<std::size_t>(id)];
      if (k % 3 == 0) {  // failed again, then converged
        auto again = row;
        again.message = "second try";
        journal->append(again);
        solve_result converged;
        converged.status = solve_status::converged;
        converged.burn_arcs = 2;
        converged.lambda0 = vec6::Constant(0.5 * static_cast<double>(id));
        converged.lambda_m0 = 1.0;
        converged.delta_v_mps = 0.25;
        converged.switch_times_s = {10.0, 20.0, 30.0};
        row = make_row(id, converged, std::nullopt, 2.0);
      }
      if (k % 2 == 0) row.message = "retried " + std::to_string(id);
      journal->append(row);
      ++replaced;
    }
  }
  REQUIRE(replaced > 1000);

  const journal_reader reader(path);
  REQUIRE(reader.latest().size() == latest.size());
  REQUIRE(reader.dropped_bytes() == 0);
  for (std::size_t i = 0; i < latest.size(); ++i) REQUIRE(reader.latest()[i].point_id == static_cast<std::int64_t>(i));
  const auto streamed_path = scratch("streamed.h5").string();
  write_table(streamed_path, header, reader);

  const auto reference_path = scratch("in-memory.h5").string();
  write_table(reference_path, sweep_table{header, latest});

  const auto streamed = read_table(streamed_path);
  require_identical_rows(streamed.rows, latest);
  require_identical_rows(read_table(reference_path).rows, latest);
  require_same_points_datasets(streamed_path, reference_path);
  std::size_t widest = 0;
  for (const auto& row : latest) widest = std::max(widest, row.switch_times_s.size());
  REQUIRE(widest == 5);
  REQUIRE(hdf5_reader(streamed_path).shape("/points/switch_times_s") == std::vector<std::size_t>{9000, 5});
  REQUIRE(streamed.header.axes.size() == 3);
  REQUIRE(streamed.header.created_utc == header.created_utc);

  // A journal read back in full agrees with the index.
  const auto contents = sweep_journal::read(path);
  REQUIRE(contents.rows.size() == latest.size() + replaced + (replaced + 2) / 3);
}

namespace {

using roeopt::test::run_result;

// The binary through tests/run_roeopt.hpp (under `wrapper`, a shell command prefix such as
// "ulimit -v N;", or none), its stdout and stderr in one `out`, in the order written (these
// tests read the progress and the messages as a terminal shows them).
run_result run_roeopt_under(const std::string& wrapper, const std::string& arguments) {
  return roeopt::test::run_roeopt_under(wrapper, arguments, "sweep-cli", roeopt::test::output_streams::merged);
}
run_result run_roeopt(const std::string& arguments) { return run_roeopt_under("", arguments); }

// A sweep child that runs only in short slices (SIGCONT, 5 ms, SIGSTOP) until its journal
// holds min_rows rows, and is left stopped there. The 231-point sweep takes ~0.7 s on one
// thread: a parent that merely polled could, descheduled on a loaded machine, see it
// finish before the signal the test sends, and the test would then fail for the
// machine's load, not the program. Stopped, the child cannot finish; a slice lasts
// 5 ms, a few of its points. `ended` says the child exited instead (its status in
// `status`, already reaped).
struct gated_child {
  std::size_t rows = 0;
  bool ended = false;
  int status = 0;
};
gated_child run_child_until_rows(pid_t pid, const fs::path& journal, std::size_t min_rows) {
  gated_child child;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (child.rows < min_rows && std::chrono::steady_clock::now() < deadline) {
    ::kill(pid, SIGCONT);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ::kill(pid, SIGSTOP);
    int status = 0;
    ::waitpid(pid, &status, WUNTRACED);  // returns once it has stopped (or ended)
    if (WIFEXITED(status) || WIFSIGNALED(status)) {
      child.ended = true;
      child.status = status;
      break;
    }
    try {
      if (fs::exists(journal)) child.rows = sweep_journal::read(journal.string()).rows.size();
    } catch (const sweep_file_error&) {  // stopped in the middle of a row: read it next slice
    }
  }
  return child;
}
// Signals a stopped child and lets it run to its end: its wait status.
int signal_and_reap(pid_t pid, int signal) {
  ::kill(pid, signal);
  ::kill(pid, SIGCONT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return status;
}

// 11 x 21 rephasing points around the feasible band (free drift, reach limit, beyond).
fs::path cli_sweep() {
  static const fs::path path = [] {
    const auto dir = sweep_dir("cli");
    write_text(dir / "map.yaml", R"(base: base.yaml
axes:
  - name: delta_a_m
    linspace: {start: -150, stop: 150, num: 11}
  - name: delta_dlambda_m
    linspace: {start: -14000, stop: 14000, num: 21}
output: map.h5
)");
    return dir / "map.yaml";
  }();
  return path;
}

const sweep_table& reference_table() {
  static const sweep_table table = [] {
    const auto out = cli_sweep().parent_path() / "reference.h5";
    const auto r = run_roeopt("sweep " + cli_sweep().string() + " --threads 2 --progress none --out " + out.string());
    INFO(r.out);
    REQUIRE((r.exit_code == 0 || r.exit_code == 4));
    return read_table(out.string());
  }();
  return table;
}

}  // namespace

TEST_CASE("sweep CLI: smoke sweep has the free-drift and infeasible rows", "[cli]") {
  const auto dir = sweep_dir("smoke");
  write_text(dir / "smoke.yaml", read_text(fs::path(ROEOPT_SOURCE_DIR) / "sweeps/smoke.yaml"));
  const auto out = dir / "smoke.h5";
  const auto r = run_roeopt("sweep " + (fs::path(ROEOPT_SOURCE_DIR) / "sweeps/smoke.yaml").string() +
                            " --progress log --out " + out.string());
  INFO(r.out);
  REQUIRE(r.exit_code == 0);
  REQUIRE(!fs::exists(journal_path_for(out.string())));
  const auto table = read_table(out.string());
  REQUIRE(table.rows.size() == 6);
  const auto& free_drift = table.rows[0];  // da = 0, D = 0
  REQUIRE(free_drift.status == point_status::converged);
  REQUIRE(free_drift.delta_v_mps == 0.0);
  REQUIRE(free_drift.burn_arcs == 0);
  REQUIRE(free_drift.switch_times_s.empty());
  REQUIRE(table.rows[2].status == point_status::infeasible);
  REQUIRE(!table.rows[2].delta_v_mps);
  REQUIRE(table.rows[2].min_thrust_N.value() > 0.035);
  for (const auto& row : table.rows) REQUIRE(row.status != point_status::failed);
  REQUIRE(r.out.find("6/6 points") != std::string::npos);

  const auto inspect = run_roeopt("inspect " + out.string());
  INFO(inspect.out);
  REQUIRE(inspect.exit_code == 0);
  REQUIRE(inspect.out.find("converged 4, infeasible 2, failed 0") != std::string::npos);

  // The table opens in h5py (Debian's python3-h5py), with its units attributes.
  // The README promises that; a machine without h5py fails here rather than skip quietly.
  const bool have_h5py =
      fs::exists("/usr/bin/python3") && std::system("/usr/bin/python3 -c 'import h5py' 2>/dev/null") == 0;
  CHECK(have_h5py);  // apt-get install python3-h5py
  if (have_h5py) {
    const std::string script = "/usr/bin/python3 -c \"import h5py; f = h5py.File('" + out.string() +
                               "'); p = f['points']; assert p['delta_v_mps'].attrs['units'] == 'm/s'; "
                               "assert p['lambda0'].shape == (6, 6); assert f.attrs['schema_version'] == 5; "
                               "assert list(f['axes']) == ['delta_a_m', 'delta_dlambda_m']\"";
    REQUIRE(std::system(script.c_str()) == 0);
  }
}

TEST_CASE("sweep CLI: a bad sweep file is exit 65 and writes nothing", "[cli]") {
  const auto dir = sweep_dir("cli-bad");
  write_text(dir / "typo.yaml",
             "base: base.yaml\naxes:\n  - name: deputy.thrust_n\n    values: [0.1, 0.2]\noutput: typo.h5\n");
  const auto r = run_roeopt("sweep " + (dir / "typo.yaml").string());
  INFO(r.out);
  REQUIRE(r.exit_code == 65);
  REQUIRE(r.out.find("typo.yaml:3") != std::string::npos);
  REQUIRE(!fs::exists(dir / "typo.h5"));
  REQUIRE(!fs::exists(dir / "typo.h5.journal"));
  const auto dry = run_roeopt("sweep " + cli_sweep().string() + " --dry-run");
  REQUIRE(dry.exit_code == 0);
  REQUIRE(dry.out.find("231 points") != std::string::npos);
}

TEST_CASE("sweep CLI: results do not depend on the thread count", "[cli]") {
  const auto& two = reference_table();
  const auto out = cli_sweep().parent_path() / "one-thread.h5";
  const auto r = run_roeopt("sweep " + cli_sweep().string() + " --threads 1 --progress none --out " + out.string());
  INFO(r.out);
  REQUIRE((r.exit_code == 0 || r.exit_code == 4));
  const auto one = read_table(out.string());
  REQUIRE(one.header.threads == 1);
  REQUIRE(two.header.threads == 2);
  REQUIRE(one.rows.size() == two.rows.size());
  for (std::size_t i = 0; i < one.rows.size(); ++i) {
    REQUIRE(one.rows[i].status == two.rows[i].status);
    REQUIRE(one.rows[i].warm_start_from == two.rows[i].warm_start_from);
    if (one.rows[i].status == point_status::converged)
      REQUIRE(one.rows[i].delta_v_mps.value() == Approx(two.rows[i].delta_v_mps.value()).epsilon(1e-12).margin(1e-300));
  }
  require_same_rows(one.rows, two.rows);
  std::size_t converged = 0, infeasible = 0;
  for (const auto& row : two.rows) {
    converged += row.status == point_status::converged;
    infeasible += row.status == point_status::infeasible;
  }
  REQUIRE(converged > 100);
  REQUIRE(infeasible > 10);
}

TEST_CASE("sweep CLI: kill -9 mid-run, then --resume, gives the uninterrupted table", "[cli]") {
  const auto out = cli_sweep().parent_path() / "killed.h5";
  const auto journal = journal_path_for(out.string());
  fs::remove(journal);
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    const std::string sweep = cli_sweep().string(), out_arg = out.string();
    const int devnull = ::open("/dev/null", O_WRONLY);
    ::dup2(devnull, 1);
    ::dup2(devnull, 2);
    ::execl(ROEOPT_BINARY, ROEOPT_BINARY, "sweep", sweep.c_str(), "--threads", "1", "--progress", "none", "--out",
            out_arg.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const auto child = run_child_until_rows(pid, journal, 40);
  REQUIRE(!child.ended);
  const std::size_t rows_at_kill = child.rows;
  const int status = signal_and_reap(pid, SIGKILL);
  REQUIRE(WIFSIGNALED(status));
  REQUIRE(rows_at_kill >= 40);
  REQUIRE(!fs::exists(out));

  // Without --resume the journal is not silently overwritten.
  const auto refused = run_roeopt("sweep " + cli_sweep().string() + " --progress none --out " + out.string());
  REQUIRE(refused.exit_code == 2);
  REQUIRE(refused.out.find("--resume") != std::string::npos);

  const auto r =
      run_roeopt("sweep " + cli_sweep().string() + " --threads 2 --resume --progress log --out " + out.string());
  INFO(r.out);
  REQUIRE((r.exit_code == 0 || r.exit_code == 4));
  const auto resumed = read_table(out.string());
  require_same_rows(resumed.rows, reference_table().rows);
  REQUIRE(!fs::exists(journal));
  // Only the missing points were solved.
  REQUIRE(r.out.find("solved now") != std::string::npos);
  const auto solved_now = std::stoul(r.out.substr(r.out.find("), ") + 3));
  REQUIRE(solved_now <= 231 - rows_at_kill);
}

TEST_CASE("sweep CLI: SIGINT stops cleanly and resumes; a changed sweep is refused", "[cli]") {
  const auto dir = cli_sweep().parent_path();
  const auto out = dir / "interrupted.h5";
  fs::remove(journal_path_for(out.string()));
  const auto log = dir / "interrupted.log";
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    const std::string sweep = cli_sweep().string(), out_arg = out.string();
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::execl(ROEOPT_BINARY, ROEOPT_BINARY, "sweep", sweep.c_str(), "--threads", "1", "--progress", "none", "--out",
            out_arg.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const auto journal = journal_path_for(out.string());
  const auto child = run_child_until_rows(pid, journal, 10);
  REQUIRE(!child.ended);
  REQUIRE(child.rows >= 10);
  const int status = signal_and_reap(pid, SIGINT);
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 130);
  const auto text = read_text(log);
  INFO(text);
  REQUIRE(text.find("interrupted: ") != std::string::npos);
  REQUIRE(text.find("of 231 points done; rerun with --resume") != std::string::npos);

  // The same points under an edited sweep file: resuming is refused.
  const auto edited = dir / "edited.yaml";
  auto sweep_text = read_text(cli_sweep());
  sweep_text.replace(sweep_text.find("num: 21"), 7, "num: 22");
  write_text(edited, sweep_text);
  const auto changed = run_roeopt("sweep " + edited.string() + " --resume --progress none --out " + out.string());
  INFO(changed.out);
  REQUIRE(changed.exit_code == 65);
  REQUIRE(changed.out.find("changed") != std::string::npos);

  const auto r = run_roeopt("sweep " + cli_sweep().string() + " --resume --progress none --out " + out.string());
  INFO(r.out);
  REQUIRE((r.exit_code == 0 || r.exit_code == 4));
  require_same_rows(read_table(out.string()).rows, reference_table().rows);
}

TEST_CASE("sweep CLI: --resume --retry-failed on a finished table solves its failed rows again", "[cli]") {
  const auto dir = cli_sweep().parent_path();
  const auto out = dir / "retried.h5";
  fs::remove(journal_path_for(out.string()));
  // The reference table with a few converged rows turned into failures: retried from
  // the same warm starts, they come back as in the reference.
  auto table = reference_table();
  std::vector<std::int64_t> faked;
  for (std::size_t i = 40; i < table.rows.size() && faked.size() < 3; i += 37) {
    auto& row = table.rows[i];
    if (row.status != point_status::converged || row.burn_arcs.value_or(0) <= 0) continue;
    row = failed_row(row.point_id, "faked failure", row.warm_start_from, 0.0);
    faked.push_back(row.point_id);
  }
  REQUIRE(faked.size() == 3);
  std::size_t failed = 0;
  for (const auto& row : table.rows) failed += row.status == point_status::failed;
  write_table(out.string(), table);

  const auto args = "sweep " + cli_sweep().string() + " --progress none --out " + out.string();
  auto r = run_roeopt(args + " --resume");
  INFO(r.out);
  REQUIRE(r.exit_code == 0);
  REQUIRE(r.out.find("is complete; nothing to do") != std::string::npos);

  r = run_roeopt(args + " --resume --retry-failed --threads 2");
  INFO(r.out);
  REQUIRE((r.exit_code == 0 || r.exit_code == 4));
  REQUIRE(!fs::exists(journal_path_for(out.string())));
  REQUIRE(std::stoul(r.out.substr(r.out.find("), ") + 3)) == failed);  // "N solved now"
  require_same_rows(read_table(out.string()).rows, reference_table().rows);
}

TEST_CASE("sweep CLI: a table that cannot be written keeps the journal, exits 74 and resumes", "[cli]") {
  const auto dir = scratch("full-disk");
  fs::create_directories(dir);
  const auto out = dir / "smoke.h5";
  const auto sweep = (fs::path(ROEOPT_SOURCE_DIR) / "sweeps/smoke.yaml").string();
  // A full disk, as the process sees it: with a 12 KB file size limit (and SIGXFSZ
  // ignored, so that write() fails with EFBIG) the journal (~2 KB) fits, the table does not.
  const auto full =
      run_roeopt_under("trap '' XFSZ; ulimit -f 12; exec", "sweep " + sweep + " --progress none --out " + out.string());
  const auto& text = full.out;
  INFO(text);
  REQUIRE(full.exit_code != -1);  // exited, not killed
  REQUIRE(full.exit_code == 74);
  REQUIRE(text.find(out.string()) != std::string::npos);
  REQUIRE(text.find("is kept; rerun with --resume") != std::string::npos);
  REQUIRE(fs::exists(journal_path_for(out.string())));
  REQUIRE(!fs::exists(out));
  for (const auto& entry : fs::directory_iterator(dir))  // no temporary file left behind
    REQUIRE(entry.path().filename().string().find(".tmp-") == std::string::npos);

  const auto r = run_roeopt("sweep " + sweep + " --resume --progress none --out " + out.string());
  INFO(r.out);
  REQUIRE(r.exit_code == 0);
  REQUIRE(r.out.find("0 solved now") != std::string::npos);
  REQUIRE(read_table(out.string()).rows.size() == 6);
  REQUIRE(!fs::exists(journal_path_for(out.string())));
}

TEST_CASE("sweep CLI: a second run on the same output exits 75 at once, naming the lock and its holder", "[cli]") {
  const auto dir = cli_sweep().parent_path();
  const auto out = dir / "locked.h5";
  const auto journal = journal_path_for(out.string());
  fs::remove(journal);
  fs::remove(out);
  reference_table();  // a shard file for the merge below
  const auto args = "sweep " + cli_sweep().string() + " --progress none --out " + out.string();
  {
    // Held here, by this process, so that no race with a run finishing can pass the test.
    const output_lock held(out.string());
    const std::string holder = "process " + std::to_string(::getpid());
    for (const auto& command :
         {args, args + " --resume", "merge " + out.string() + " " + (dir / "reference.h5").string()}) {
      INFO(command);
      const auto started = std::chrono::steady_clock::now();
      const auto r = run_roeopt(command);
      INFO(r.out);
      REQUIRE(r.exit_code == 75);
      REQUIRE(std::chrono::steady_clock::now() - started < std::chrono::seconds(5));
      REQUIRE(r.out.find(out.string() + ".lock") != std::string::npos);
      REQUIRE(r.out.find(holder) != std::string::npos);
      REQUIRE(!fs::exists(journal));  // nothing touched
      REQUIRE(!fs::exists(out));
    }
  }
  // A running sweep holds it, with its own PID.
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    const std::string sweep = cli_sweep().string(), out_arg = out.string();
    const int devnull = ::open("/dev/null", O_WRONLY);
    ::dup2(devnull, 1);
    ::dup2(devnull, 2);
    ::execl(ROEOPT_BINARY, ROEOPT_BINARY, "sweep", sweep.c_str(), "--threads", "1", "--progress", "none", "--out",
            out_arg.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const auto child = run_child_until_rows(pid, journal, 5);
  REQUIRE(!child.ended);
  std::string refusal;
  try {
    const output_lock second(out.string());  // the child holds it, stopped mid-sweep
  } catch (const sweep_file_error& e) {
    if (e.kind() == sweep_error_kind::locked) refusal = e.what();
  }
  const int status = signal_and_reap(pid, SIGINT);
  INFO(refusal);
  REQUIRE(child.rows >= 5);
  REQUIRE(refusal.find("process " + std::to_string(pid)) != std::string::npos);
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 130);           // interrupted: stopped, it could not finish first
  REQUIRE(!fs::exists(out.string() + ".lock"));  // released by the interrupted run
  REQUIRE(fs::exists(journal));
  const auto r = run_roeopt(args + " --resume --threads 2");
  INFO(r.out);
  REQUIRE((r.exit_code == 0 || r.exit_code == 4));
  require_same_rows(read_table(out.string()).rows, reference_table().rows);
}

TEST_CASE("sweep CLI: --resume refuses a journal of another roeopt version or commit", "[cli]") {
  const auto dir = scratch("version");
  fs::create_directories(dir);
  const auto sweep = (fs::path(ROEOPT_SOURCE_DIR) / "sweeps/smoke.yaml").string();
  const auto out = dir / "smoke.h5";
  auto r = run_roeopt("sweep " + sweep + " --progress none --out " + out.string());
  REQUIRE(r.exit_code == 0);
  const auto finished = read_table(out.string());
  fs::remove(out);
  // The journal of an interrupted run, 4 of its 6 rows written, by the given build.
  const auto journal_by = [&](const std::string& version, const std::string& commit) {
    const journal_header header{finished.header.sweep_hash, 6, 1, 1, version, commit};
    auto journal = sweep_journal::create(journal_path_for(out.string()), header);
    for (std::size_t i = 0; i < 4; ++i) journal->append(finished.rows[i]);
  };
  const auto args = "sweep " + sweep + " --resume --progress none --out " + out.string();
  journal_by("0.0.1-other", roeopt::git_commit);
  r = run_roeopt(args);
  INFO(r.out);
  REQUIRE(r.exit_code == 65);
  REQUIRE(r.out.find("roeopt 0.0.1-other") != std::string::npos);
  REQUIRE(r.out.find("another version") != std::string::npos);
  REQUIRE(r.out.find("this is roeopt " + std::string(roeopt::version_string)) != std::string::npos);
  REQUIRE(r.out.find("--allow-version-change") != std::string::npos);
  journal_by(roeopt::version_string, "0123456789ab");
  r = run_roeopt(args);
  INFO(r.out);
  REQUIRE(r.exit_code == 65);
  REQUIRE(r.out.find("commit 0123456789ab") != std::string::npos);
  REQUIRE(r.out.find("another commit") != std::string::npos);
  REQUIRE(!fs::exists(out));
  r = run_roeopt(args + " --allow-version-change");
  INFO(r.out);
  REQUIRE(r.exit_code == 0);
  REQUIRE(r.out.find("2 solved now") != std::string::npos);
  REQUIRE(read_table(out.string()).rows.size() == 6);
  // A finished table of another build, with a failed row to retry: refused the same way.
  auto table = finished;
  table.header.git_commit = "0123456789ab";
  table.rows[1] = failed_row(table.rows[1].point_id, "faked failure", table.rows[1].warm_start_from, 0.0);
  write_table(out.string(), table);
  r = run_roeopt(args + " --retry-failed");
  REQUIRE(r.exit_code == 65);
  REQUIRE(r.out.find("commit 0123456789ab") != std::string::npos);
}

TEST_CASE("sweep CLI: a journal write that fails mid-run exits 74, and the journal resumes", "[cli]") {
  const auto dir = cli_sweep().parent_path();
  const auto out = dir / "journal-full.h5";
  const auto journal = journal_path_for(out.string());
  fs::remove(journal);
  fs::remove(out);
  // A full disk for the journal itself: with a 16 KB file size limit (SIGXFSZ ignored, so
  // write() fails with EFBIG) about 40 of the 231 rows fit. std::system's /bin/sh is dash,
  // whose `ulimit -f` counts 512-byte blocks: 32 of them. (At 8 KB the rows that fit, 21,
  // fell to 20 when the row gained columns.)
  const auto full =
      run_roeopt_under("trap '' XFSZ; ulimit -f 32; exec",
                       "sweep " + cli_sweep().string() + " --threads 2 --progress none --out " + out.string());
  const auto& text = full.out;
  INFO(text);
  REQUIRE(full.exit_code != -1);  // exited, not killed
  REQUIRE(full.exit_code == 74);
  REQUIRE(text.find("nothing more is written to it") != std::string::npos);
  REQUIRE(text.find("rerun with --resume") != std::string::npos);
  REQUIRE(!fs::exists(out));
  const journal_reader reader(journal);
  REQUIRE(reader.dropped_bytes() == 0);  // the torn record was cut off
  const auto kept = reader.latest().size();
  INFO("rows kept " << kept);
  REQUIRE(kept > 20);
  REQUIRE(kept < 231);
  const auto r =
      run_roeopt("sweep " + cli_sweep().string() + " --resume --threads 2 --progress none --out " + out.string());
  INFO(r.out);
  REQUIRE((r.exit_code == 0 || r.exit_code == 4));
  require_same_rows(read_table(out.string()).rows, reference_table().rows);
}

TEST_CASE("sweep CLI: the table and its directory reach the disk before the journal is removed", "[cli]") {
  if (std::system("command -v strace > /dev/null 2>&1") != 0) {
    WARN("skipped: strace not installed");
    return;
  }
  const auto dir = fs::canonical(fs::path(scratch("durable")).parent_path()) / "durable";
  fs::create_directories(dir);
  const auto out = (dir / "smoke.h5").string();
  const auto trace = (dir / "trace.txt").string();
  const auto traced = run_roeopt_under(
      "strace -f -qq -e trace=openat,fsync,fdatasync,rename,renameat,renameat2,unlink,unlinkat -o " + trace,
      "sweep " + std::string(ROEOPT_SOURCE_DIR) + "/sweeps/smoke.yaml --progress none --out " + out);
  REQUIRE(traced.exit_code == 0);
  std::vector<std::string> lines;
  {
    std::ifstream in(trace);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
  }
  // The first line from `from` on that holds `needle` and succeeded (strace pads before "= 0").
  const auto find = [&](const std::string& needle, std::size_t from) {
    for (std::size_t i = from; i < lines.size(); ++i)
      if (lines[i].find(needle) != std::string::npos && lines[i].size() > 3 &&
          lines[i].compare(lines[i].size() - 3, 3, "= 0") == 0)
        return i;
    return lines.size();
  };
  const auto fd_of = [&](std::size_t line) { return lines[line].substr(lines[line].rfind("= ") + 2); };
  const std::size_t rename_at = find("\"" + out + "\")", 0);
  REQUIRE(rename_at < lines.size());
  REQUIRE(lines[rename_at].find("rename") != std::string::npos);
  // The temporary file, opened again read-only and fsync'ed before the rename...
  std::size_t open_tmp = lines.size();
  for (std::size_t i = 0; i < rename_at; ++i)
    if (lines[i].find("openat(") != std::string::npos && lines[i].find(out + ".tmp-") != std::string::npos &&
        lines[i].find("O_RDONLY") != std::string::npos)
      open_tmp = i;
  REQUIRE(open_tmp < rename_at);
  REQUIRE(find("fsync(" + fd_of(open_tmp) + ")", open_tmp) < rename_at);
  // ... the directory fsync'ed after it, and only then the journal removed.
  std::size_t open_dir = lines.size();
  for (std::size_t i = rename_at; i < lines.size() && open_dir == lines.size(); ++i)
    if (lines[i].find("O_DIRECTORY") != std::string::npos && lines[i].find("= -1") == std::string::npos) open_dir = i;
  REQUIRE(open_dir < lines.size());
  const std::size_t dir_synced = find("fsync(" + fd_of(open_dir) + ")", open_dir);
  const std::size_t journal_removed = find("\"" + out + ".journal\")", rename_at);
  INFO(read_text(trace));
  REQUIRE(dir_synced < lines.size());
  REQUIRE(journal_removed < lines.size());
  REQUIRE(lines[journal_removed].find("unlink") != std::string::npos);
  REQUIRE(dir_synced < journal_removed);
}

namespace {

// A delta_a x delta_dlambda map of the given sizes over base.yaml, written to `output`.
std::string map_sweep_text(int num_a, int num_dlambda, const std::string& output) {
  return "base: base.yaml\naxes:\n  - name: delta_a_m\n    linspace: {start: -150, stop: 150, num: " +
         std::to_string(num_a) + "}\n  - name: delta_dlambda_m\n    linspace: {start: -14000, stop: 14000, num: " +
         std::to_string(num_dlambda) + "}\noutput: " + output + "\n";
}

}  // namespace

TEST_CASE("sweep CLI: a 10^10-point sweep exits 65 naming the limit, at once and in little memory", "[cli]") {
  const auto dir = sweep_dir("huge");
  write_text(dir / "huge.yaml", map_sweep_text(100000, 100000, "huge.h5"));
  const auto started = std::chrono::steady_clock::now();
  // 1 GB of address space: 10^10 points of anything would not fit.
  const auto r = run_roeopt("sweep " + (dir / "huge.yaml").string() + " --dry-run");
  INFO(r.out);
  REQUIRE(r.exit_code == 65);
  REQUIRE(r.out.find("more than 1e8 points") != std::string::npos);
  REQUIRE(std::chrono::steady_clock::now() - started < std::chrono::seconds(10));
  const auto limited = run_roeopt_under("ulimit -v 1000000;", "sweep " + (dir / "huge.yaml").string());
  REQUIRE(limited.exit_code != -1);  // exited, not killed
  REQUIRE(limited.exit_code == 65);
  REQUIRE(!fs::exists(dir / "huge.h5.journal"));
}

TEST_CASE("sweep CLI: a --shard that names no shard is a usage error (exit 2), before any solve", "[cli]") {
  // 6e6 points leave room for more shards than max_shards (2^22), which shard_range
  // would refuse by an exception (exit 70) if the CLI let them through.
  const auto dir = sweep_dir("bad-shards");
  write_text(dir / "wide.yaml", map_sweep_text(3000, 2000, "wide.h5"));
  for (const std::string shard : {"0/2", "3/2", "1/0", "1/2x", "1/5000000"}) {
    const auto r = run_roeopt("sweep " + (dir / "wide.yaml").string() + " --dry-run --shard " + shard);
    INFO(shard << ": " << r.out);
    CHECK(r.exit_code == 2);  // exit_usage (app/commands.hpp)
    CHECK(r.out.find("--shard") != std::string::npos);
  }
  CHECK(!fs::exists(dir / "wide.h5.journal"));
}

TEST_CASE("sweep CLI: two shards merged equal the unsharded table; merge refuses bad sets", "[cli]") {
  const auto dir = cli_sweep().parent_path();
  const auto s1 = (dir / "s1.h5").string(), s2 = (dir / "s2.h5").string(), merged = (dir / "merged.h5").string();
  for (const auto& [k, path] : {std::pair{1, s1}, std::pair{2, s2}}) {
    const auto r = run_roeopt("sweep " + cli_sweep().string() + " --shard " + std::to_string(k) +
                              "/2 --progress none --out " + path);
    INFO(r.out);
    REQUIRE((r.exit_code == 0 || r.exit_code == 4));
  }
  REQUIRE(read_table(s1).rows.size() == 115);
  auto r = run_roeopt("merge " + merged + " " + s2 + " " + s1);
  INFO(r.out);
  REQUIRE(r.exit_code == 0);
  require_same_rows(read_table(merged).rows, reference_table().rows);

  r = run_roeopt("merge " + (dir / "m2.h5").string() + " " + s1);
  REQUIRE(r.exit_code != 0);
  REQUIRE(r.out.find("missing") != std::string::npos);
  r = run_roeopt("merge " + (dir / "m3.h5").string() + " " + s1 + " " + s2 + " " + s1);
  REQUIRE(r.exit_code != 0);
  REQUIRE(r.out.find("appears in both") != std::string::npos);
  REQUIRE(!fs::exists(dir / "m2.h5"));
  REQUIRE(!fs::exists(dir / "m3.h5"));
}

TEST_CASE("sweep CLI: corrupt, foreign and non-HDF5 files are refused by --resume and merge", "[cli]") {
  const auto dir = cli_sweep().parent_path();
  const auto good = dir / "reference.h5";
  reference_table();
  const auto truncated = dir / "truncated.h5", foreign = dir / "foreign.h5", text = dir / "text.h5";
  fs::remove(truncated);
  fs::copy_file(good, truncated);
  fs::resize_file(truncated, fs::file_size(good) / 3);
  {
    hdf5_writer w(foreign.string());
    w.write_doubles("/x", {1.0, 2.0}, "m");
    w.commit();
  }
  write_text(text, "this is not an HDF5 file\n");
  for (const auto& bad : {truncated, foreign, text}) {
    INFO(bad);
    auto r = run_roeopt("sweep " + cli_sweep().string() + " --resume --progress none --out " + bad.string());
    INFO(r.out);
    REQUIRE(r.exit_code != 0);
    REQUIRE(r.out.find(bad.string()) != std::string::npos);
    r = run_roeopt("merge " + (dir / "never.h5").string() + " " + bad.string());
    INFO(r.out);
    REQUIRE(r.exit_code != 0);
    REQUIRE(r.out.find(bad.string()) != std::string::npos);
    r = run_roeopt("inspect " + bad.string());
    REQUIRE(r.exit_code != 0);
  }
  REQUIRE(!fs::exists(dir / "never.h5"));
  // A journal that is not one is refused as well.
  const auto out = dir / "badjournal.h5";
  write_text(journal_path_for(out.string()), "garbage garbage garbage");
  const auto r = run_roeopt("sweep " + cli_sweep().string() + " --resume --progress none --out " + out.string());
  REQUIRE(r.exit_code == 74);
  REQUIRE(r.out.find("not a roeopt sweep journal") != std::string::npos);
}

TEST_CASE("sweep CLI: sampled points agree with single solves to 1e-9", "[cli]") {
  const auto& table = reference_table();
  const auto base = cli_sweep().parent_path() / "base.yaml";
  int compared = 0;
  for (std::size_t i = 7; i < table.rows.size() && compared < 4; i += 29) {
    const auto& row = table.rows[i];
    if (row.status != point_status::converged) continue;
    const double da = table.header.axes[0].values[static_cast<std::size_t>(row.point_id) / 21];
    const double dl = table.header.axes[1].values[static_cast<std::size_t>(row.point_id) % 21];
    std::ostringstream args;
    args.precision(17);
    args << "solve " << base.string() << " --json --set maneuver.roe_initial_m[0]=" << da
         << " --set maneuver.roe_final_m[0]=" << da << " --set maneuver.roe_final_m[1]=" << dl;
    const auto r = run_roeopt(args.str());
    INFO(r.out);
    REQUIRE(r.exit_code == 0);
    const auto at = r.out.find("\"delta_v_mps\":");
    REQUIRE(at != std::string::npos);
    const double dv = std::stod(r.out.substr(at + 14));
    REQUIRE(row.delta_v_mps.value() == Approx(dv).epsilon(1e-9));
    ++compared;
  }
  REQUIRE(compared >= 3);
}

TEST_CASE("a converged point whose warm start failed is recorded as a cold start", "[unit]") {
  solve_result r;
  r.status = solve_status::converged;
  r.warm_started = false;  // Newton failed from the neighbour's guess; the cold path converged
  CHECK(!sweep::make_row(7, r, 6, 0.0).warm_start_from);
  r.warm_started = true;
  CHECK(sweep::make_row(7, r, 6, 0.0).warm_start_from == 6);
  r.status = solve_status::failed;  // no answer: the attempted warm start is kept
  r.warm_started = false;
  CHECK(sweep::make_row(7, r, 6, 0.0).warm_start_from == 6);
}

TEST_CASE("sweep CLI: every feasible point of every shipped sweep converges", "[cli][shipped]") {
  // Required: none of the shipped maps' points is `failed`. The overnight
  // map is the longest part of CI (about 65 s on 2 threads here).
  for (const char* name : {"rephasing-map", "overnight-map", "thrust-trade-2d", "thrust-trade-3d", "smoke"}) {
    INFO(name);
    const auto out = scratch(std::string("shipped-") + name + ".h5");
    const auto r =
        run_roeopt("sweep " + (fs::path(ROEOPT_SOURCE_DIR) / "sweeps" / (std::string(name) + ".yaml")).string() +
                   " --threads 2 --progress none --out " + out.string());
    INFO(r.out);
    CHECK(r.exit_code == 0);
    const auto table = read_table(out.string());
    REQUIRE(static_cast<std::int64_t>(table.rows.size()) == table.header.total_points);
    int failed = 0, infeasible = 0;
    for (const auto& row : table.rows) {
      if (row.status == point_status::failed) {
        ++failed;
        UNSCOPED_INFO("failed point " << row.point_id << ": " << row.message);
      }
      if (row.status == point_status::infeasible) {
        ++infeasible;
        CHECK(row.message.rfind("infeasible: thrust", 0) == 0);  // below its min_thrust_N
        CHECK(std::isfinite(row.min_thrust_N.value_or(NAN)));
      }
    }
    CHECK(failed == 0);
    CHECK(infeasible > 0);  // each shipped sweep reaches beyond the reach limit
  }
}

TEST_CASE("sweep table: files that crash or hang HDF5 itself are refused, naming the file", "[unit]") {
  // tests/fuzz/hdf5-bugs: inputs on which Debian 12's HDF5 1.10.8 dies (SIGBUS, SIGSEGV)
  // or never returns, inside the library. read_table reads in a child process: each is
  // a sweep_file_error of kind corrupt (exit 74), and this process lives on. The time
  // limit is the test hook's 2 s (the default is 60 s and up) for the hang.
  ::setenv("ROEOPT_TABLE_READ_LIMIT_S", "2", 1);
  const fs::path bugs = fs::path(ROEOPT_SOURCE_DIR) / "tests/fuzz/hdf5-bugs";
  // The last five: corrupt local heaps on which HDF5 asks malloc for 1 TB and for 4 GB
  // (CI and local fuzz runs): the first fatal to a sanitized child (then kind corrupt, as
  // the others), a failed open where malloc returns NULL (a release build: not a sweep
  // table); the second never touches what it got, and the open fails; and an attribute
  // name that HDF5 strdup()s past its buffer, fatal to a sanitized child only (a release
  // build reads a wrong attribute and refuses it); a 3 GB variable-length string
  // (below); and a stack smashed in H5T__bit_get_d, fatal to a release child only.
  // Either way refused, naming the file; only the kind and the wording depend on the build.
  struct bug_file {
    const char* name;
    bool always_fatal;  // kills the child in every build: kind corrupt, "refusing it"
  };
  for (const bug_file bug : {bug_file{"bus-in-H5T__bit_copy-schema3-table.h5", true},
                             bug_file{"memcpy-overlap-in-H5HG_read-schema3-table.h5", true},
                             bug_file{"hang-in-H5HG_read-smoke-table-heap-zeroed.h5", true},
                             bug_file{"alloc-too-big-in-H5C_protect-local-heap-table.h5", false},
                             bug_file{"alloc-4GB-in-H5HL_protect-local-heap-table.h5", false},
                             bug_file{"strdup-overflow-in-H5Aexists_by_name-table.h5", false},
                             bug_file{"alloc-3GB-in-H5T__conv_vlen-attribute-table.h5", false},
                             bug_file{"stack-smash-in-H5T__bit_get_d-table.h5", false}}) {
    const std::string path = (bugs / bug.name).string();
    INFO(path);
    const auto started = std::chrono::steady_clock::now();
    try {
      (void)read_table(path);
      FAIL("read");
    } catch (const sweep_file_error& e) {
      CHECK_THAT(e.what(), Catch::Contains(path));
      if (bug.always_fatal) {
        CHECK(e.kind() == sweep_error_kind::corrupt);
        CHECK_THAT(e.what(), Catch::Contains("refusing it"));
      }
    }
    // The hang is cut at the limit; the crashes end at once (20 s: a sanitized child).
    CHECK(std::chrono::steady_clock::now() - started < std::chrono::seconds(20));
  }
  // The 3 GB variable-length string: the child's bounded address space makes HDF5's
  // allocation fail instead of touching it (6 GB resident before the bound). Every child
  // of this process so far stayed far below 2 GB; a sanitized build sets no bound.
#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define ROEOPT_TEST_SANITIZED
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define ROEOPT_TEST_SANITIZED
#endif
#ifndef ROEOPT_TEST_SANITIZED
  rusage children{};
  REQUIRE(::getrusage(RUSAGE_CHILDREN, &children) == 0);
  CHECK(children.ru_maxrss < 2L * 1024 * 1024);  // [KB]
#endif
  ::unsetenv("ROEOPT_TABLE_READ_LIMIT_S");
  // A good table still reads, whole, through the child and its copy.
  const auto dir = scratch("isolated");
  fs::create_directories(dir);
  sweep_table table;
  table.header.sweep_hash = "abc";
  table.header.total_points = 3;
  table.header.shape = {3};
  table.header.axes = {{"delta_a_m", 0, {0, 1, 2}, "m"}};
  for (std::int64_t id = 0; id < 3; ++id)
    table.rows.push_back(make_row(id, fake_solve(id, std::nullopt), std::nullopt, 0.1));
  const auto good = (dir / "good.h5").string();
  write_table(good, table);
  const auto back = read_table(good);
  require_identical_rows(back.rows, read_table_in_process(good).rows);
  CHECK(back.header.sweep_hash == "abc");
}

namespace {
std::atomic<int> forks_seen{0};
void count_fork() { forks_seen.fetch_add(1); }
}  // namespace

TEST_CASE("sweep table: the reader is spawned, not forked, and reads with other threads running", "[unit]") {
  // A fork() of this process runs its pthread_atfork handlers; posix_spawn (glibc's
  // clone(CLONE_VFORK) and exec) runs none. So a handler that counts forks stays at 0
  // while read_table reads, with threads allocating and locking meanwhile (the host a
  // Python user's threads or OpenMP's pool make). Before the reader was spawned, each
  // read_table forked once: this count was the number of reads.
  static const bool registered = ::pthread_atfork(count_fork, nullptr, nullptr) == 0;
  REQUIRE(registered);
  const auto dir = scratch("spawned");
  fs::create_directories(dir);
  sweep_table table;
  table.header.sweep_hash = "spawned";
  table.header.total_points = 4;
  table.header.shape = {4};
  table.header.axes = {{"delta_a_m", 0, {0, 1, 2, 3}, "m"}};
  for (std::int64_t id = 0; id < 4; ++id)
    table.rows.push_back(make_row(id, fake_solve(id, std::nullopt), std::nullopt, 0.1));
  const auto good = (dir / "good.h5").string();
  write_table(good, table);
  std::atomic<bool> stop{false};
  std::vector<std::thread> busy;
  std::mutex shared;
  for (int k = 0; k < 3; ++k)
    busy.emplace_back([&] {
      while (!stop.load()) {
        const std::lock_guard<std::mutex> lock(shared);
        std::vector<double> churn(1000, 1.0);  // malloc's locks held now and then
        (void)churn;
      }
    });
  const int before = forks_seen.load();
  for (int k = 0; k < 5; ++k) {
    const auto back = read_table(good);
    CHECK(back.rows.size() == 4);
    CHECK(back.header.sweep_hash == "spawned");
  }
  stop = true;
  for (auto& t : busy) t.join();
  CHECK(forks_seen.load() == before);
  // The reader executable is this program (its main() hands over to the reader), and a
  // missing one is a clear error naming the file, not a crash.
  CHECK(table_reader_executable() == "/proc/self/exe");
  set_table_reader_executable((dir / "no-such-reader").string());
  REQUIRE_THROWS_WITH(read_table(good), Catch::Contains(good) && Catch::Contains("no-such-reader"));
  set_table_reader_executable("/proc/self/exe");
}
