// roeopt._core: the thin pybind11 layer under `import roeopt` (src/python/roeopt).
// Same library, same validation and the same JSON as the CLI: each call takes a config
// (a file, or YAML text made from a dict by the Python side), resolves it with
// config_document exactly as `roeopt solve` does, and returns the `--json` text, which
// the Python side parses, so the keys stay those of the CLI as the JSON grows. The GIL
// is released around everything that does not touch Python objects.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/commands.hpp"
#include "io/case_config.hpp"
#include "io/impulsive_report.hpp"
#include "io/isp_trade_report.hpp"
#include "io/json_report.hpp"
#include "io/plan_exports.hpp"
#include "io/sweep_config.hpp"
#include "io/sweep_table.hpp"
#include "io/text_util.hpp"
#include "roeopt_version.hpp"
#include "solve/burn_constraints.hpp"
#include "solve/passive_safety.hpp"
#include "solve/isp_trade.hpp"
#include "solve/solver.hpp"
#include "solve/truth_check.hpp"

namespace py = pybind11;

namespace {

// The config as given: a file (text empty) or YAML text with a name for its messages.
struct config_source {
  std::string name;
  std::optional<std::string> text;
};

roeopt::case_config resolve_config(const config_source& source, const std::vector<std::string>& overrides) {
  roeopt::config_document doc = source.text ? roeopt::config_document::parse(*source.text, source.name)
                                            : roeopt::config_document::load_file(source.name);
  for (const auto& assignment : overrides) doc.apply_override(assignment);
  return doc.resolve();
}

// The solver's own precondition failures are bad input too (as `roeopt solve` reports them).
[[noreturn]] void rethrow_as_config_error(const config_source& source, const std::invalid_argument& error) {
  throw roeopt::config_error(source.name, 0, "", error.what());
}

template <class Fill>
py::array_t<double> matrix(std::size_t rows, std::size_t cols, Fill fill) {
  py::array_t<double> out({rows, cols});
  auto view = out.mutable_unchecked<2>();
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t c = 0; c < cols; ++c) view(static_cast<py::ssize_t>(r), static_cast<py::ssize_t>(c)) = fill(r, c);
  return out;
}

py::array_t<double> vector_array(const std::vector<double>& values) {
  py::array_t<double> out(values.size());
  std::copy(values.begin(), values.end(), out.mutable_data());
  return out;
}

py::dict trajectory_dict(const roeopt::trajectory_samples& t) {
  py::dict out;
  out["t_s"] = vector_array(t.t_s);
  out["arg_latitude_rad"] = vector_array(t.arg_latitude_rad);
  out["roe_m"] =
      matrix(t.roe_m.size(), 6, [&](std::size_t r, std::size_t c) { return t.roe_m[r](static_cast<Eigen::Index>(c)); });
  out["mass_kg"] = vector_array(t.mass_kg);
  py::array_t<std::int8_t> thrust_on(t.thrust_on.size());
  for (std::size_t k = 0; k < t.thrust_on.size(); ++k)
    thrust_on.mutable_data()[k] = static_cast<std::int8_t>(t.thrust_on[k]);
  out["thrust_on"] = thrust_on;
  out["alpha_rad"] = vector_array(t.alpha_rad);
  out["beta_rad"] = vector_array(t.beta_rad);
  out["switching_function"] = vector_array(t.switching);
  out["hill_m"] = matrix(t.hill_m.size(), 3,
                         [&](std::size_t r, std::size_t c) { return t.hill_m[r](static_cast<Eigen::Index>(c)); });
  return out;
}

// (json text, trajectory dict or None, resolved config YAML)
py::tuple solve(const std::string& name, std::optional<std::string> text, const std::vector<std::string>& overrides,
                std::optional<std::vector<double>> guess_lambda0, std::optional<double> guess_lambda_m0,
                std::optional<std::string> guess_path, bool trajectory, const std::string& burns_path,
                const std::string& opm_path, const std::string& oem_path) {
  const roeopt::export_paths exports{burns_path, opm_path, oem_path};
  const config_source source{name, std::move(text)};
  std::string json;
  std::optional<roeopt::trajectory_samples> samples;
  roeopt::case_config config;
  {
    py::gil_scoped_release release;
    config = resolve_config(source, overrides);
    roeopt::require_epoch(config, exports);
    if (guess_path) config.guess = roeopt::read_guess_json(*guess_path);
    if (guess_lambda0) {
      if (guess_lambda0->size() != 4 && guess_lambda0->size() != 6)
        throw roeopt::config_error("guess", 0, "lambda0", "must be a list of 4 or 6 numbers");
      roeopt::costate_guess guess;
      for (std::size_t i = 0; i < guess_lambda0->size(); ++i)
        guess.lambda0(static_cast<Eigen::Index>(i)) = (*guess_lambda0)[i];
      guess.lambda_m0 = guess_lambda_m0.value_or(1.0);
      config.guess = guess;
    }
    roeopt::solve_result result;
    try {
      // As `roeopt solve`: the same solve_case (operations, truth, safety, the eclipse's reference).
      result = roeopt::solve_case(config);
    } catch (const std::invalid_argument& error) {
      rethrow_as_config_error(source, error);
    }
    // As `roeopt solve --out`: converged and failed results have a trajectory.
    if (trajectory && result.status != roeopt::solve_status::infeasible)
      samples = roeopt::sample_trajectory(config.problem, config.solver, result, config.output.trajectory_samples);
    // As `roeopt solve --burns/--opm/--oem`: a plan that is not converged writes nothing
    // (the result says why); a file that cannot be written raises.
    if (exports.any() && result.status == roeopt::solve_status::converged)
      roeopt::write_plan_exports(config, result, exports);
    json = roeopt::to_json(config, result);
  }
  return py::make_tuple(json, samples ? py::object(trajectory_dict(*samples)) : py::object(py::none()),
                        config.resolved_yaml);
}

// roeopt export TABLE --point N: the table point's exports (a ConfigError without an
// epoch; ValueError for a missing or unconverged point; OSError-like RuntimeError for files).
void export_point(const std::string& table, std::int64_t point, const std::string& burns_path,
                  const std::string& opm_path, const std::string& oem_path, const std::string& epoch,
                  const std::string& truth_model) {
  const roeopt::export_paths exports{burns_path, opm_path, oem_path};
  py::gil_scoped_release release;
  roeopt::table_point p;
  try {
    p = roeopt::read_table_point(table, point);
  } catch (const std::out_of_range& e) {
    throw std::invalid_argument(e.what());
  } catch (const roeopt::point_not_exportable& e) {
    throw std::invalid_argument(e.what());
  }
  if (!epoch.empty()) {
    try {
      p.config.epoch = roeopt::parse_utc_time(epoch);
    } catch (const std::invalid_argument& e) {
      throw roeopt::config_error("epoch", 0, "epoch", e.what());
    }
  }
  if (!truth_model.empty()) {
    const auto model = roeopt::truth_model_from_string(truth_model);
    if (!model) throw roeopt::config_error("truth", 0, "truth.model", "must be two-body or j2");
    p.config.truth.enabled = true;
    p.config.truth.model = *model;
  }
  roeopt::write_plan_exports(p.config, p.plan, exports);
}

std::string impulsive(const std::string& name, std::optional<std::string> text,
                      const std::vector<std::string>& overrides, double isp_s, const std::vector<double>& times_s,
                      const std::vector<double>& arg_latitudes_rad) {
  const config_source source{name, std::move(text)};
  py::gil_scoped_release release;
  const roeopt::case_config config = resolve_config(source, overrides);
  if (!(isp_s > 0)) throw roeopt::config_error(name, 0, "isp_s", "must be positive");
  try {
    return roeopt::to_json(roeopt::run_impulsive(config.problem, times_s, arg_latitudes_rad), isp_s,
                           config.problem.mass_kg, config.eclipse);
  } catch (const std::invalid_argument& error) {
    rethrow_as_config_error(source, error);
  }
}

// `roeopt isp-trade CONFIG --json` (app/cmd_isp_trade.cpp): the power as its --power
// (an override after the others), the Isp range as its --isp, the same refusal of a
// config without power, the same JSON; the time is that of isp_trade alone, as there.
std::string isp_trade(const std::string& name, std::optional<std::string> text,
                      const std::vector<std::string>& overrides, std::optional<double> power_W,
                      std::optional<std::vector<double>> isp_range_s) {
  roeopt::isp_trade_options trade;
  if (isp_range_s) {
    if (isp_range_s->size() != 2 || !((*isp_range_s)[0] > 0) || !((*isp_range_s)[1] > (*isp_range_s)[0]) ||
        !std::isfinite((*isp_range_s)[1]))
      throw py::value_error("isp must be (lo, hi) with 0 < lo < hi [s]");
    trade.isp_low_s = (*isp_range_s)[0];
    trade.isp_high_s = (*isp_range_s)[1];
  }
  if (power_W && !(*power_W > 0 && std::isfinite(*power_W))) throw py::value_error("power_W must be positive [W]");
  const config_source source{name, std::move(text)};
  py::gil_scoped_release release;
  std::vector<std::string> assignments = overrides;
  if (power_W) assignments.push_back("deputy.power_W=" + roeopt::format_round_trip(*power_W));
  const roeopt::case_config config = resolve_config(source, assignments);
  roeopt::require_power_supply(config);
  try {
    const auto started = std::chrono::steady_clock::now();
    const roeopt::isp_trade_result result = roeopt::isp_trade(config.problem, config.solver, trade);
    const double time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return roeopt::to_json(config, result, time_s);
  } catch (const std::invalid_argument& error) {
    rethrow_as_config_error(source, error);
  }
}

// The ROE the deputy drifts to without thrust over the transfer, Phi(tf, 0) X0 in the
// config's own planner model (Xf minus the required change), a_c-scaled [m], 6 entries.
std::vector<double> free_drift(const std::string& name, std::optional<std::string> text,
                               const std::vector<std::string>& overrides) {
  const config_source source{name, std::move(text)};
  py::gil_scoped_release release;
  const roeopt::case_config config = resolve_config(source, overrides);
  const roeopt::vec6 drifted = config.problem.roe_final_m - config.problem.required_change();
  return {drifted.data(), drifted.data() + drifted.size()};
}

// Validates the sweep file (config_error with its key and rule) and gives its output path.
std::string sweep_output(const std::string& path) {
  py::gil_scoped_release release;
  return roeopt::load_sweep_file(path).output_path;
}

// Runs `roeopt sweep` (commands.hpp): its report and messages go to streams of this
// call, returned as text, or with `progress` to the process's std::cout and std::cerr
// (the progress lines as they come). std::cout's buffer is never swapped: the host may
// have threads of its own writing to it.
py::tuple run_sweep(const std::string& path, int threads, const std::string& out, bool resume, bool retry_failed,
                    bool progress, const std::vector<std::string>& truth, bool force) {
  std::ostringstream captured_out, captured_err;
  int code = 0;
  {
    py::gil_scoped_release release;
    code =
        roeopt::app::run_sweep_command(path, threads, out, resume, retry_failed, progress ? "log" : "none", truth,
                                       force, progress ? std::cout : captured_out, progress ? std::cerr : captured_err);
  }
  return py::make_tuple(code, captured_out.str(), captured_err.str());
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "roeopt's C++ core (use the `roeopt` package, not this module).";
  m.attr("__version__") = roeopt::version_string;
  m.attr("git_commit") = roeopt::git_commit;
  // sweep(resume=True) reads its table in a separate process (io/sweep_table.hpp,
  // read_table), spawned, never forked, from this possibly threaded interpreter: the
  // roeopt executable built with this module.
  roeopt::set_table_reader_executable(ROEOPT_READER_EXECUTABLE);

  // ConfigError(ValueError): file, line, key, rule as attributes, as config_error holds them.
  static py::exception<roeopt::config_error> config_error_type(m, "ConfigError", PyExc_ValueError);
  // NOLINTNEXTLINE(performance-unnecessary-value-param): pybind11's translator type is void (*)(std::exception_ptr)
  py::register_exception_translator([](std::exception_ptr thrown) {
    try {
      if (thrown) std::rethrow_exception(thrown);
    } catch (const roeopt::config_error& error) {
      // (py::exception::operator() would only set the error: call the type itself.)
      py::object instance = py::reinterpret_borrow<py::object>(config_error_type.ptr())(error.what());
      instance.attr("file") = error.file();
      instance.attr("line") = error.line();
      instance.attr("key") = error.key();
      instance.attr("rule") = error.rule();
      PyErr_SetObject(config_error_type.ptr(), instance.ptr());
    }
  });

  m.def("solve", &solve, py::arg("name"), py::arg("text"), py::arg("overrides"), py::arg("guess_lambda0"),
        py::arg("guess_lambda_m0"), py::arg("guess_path"), py::arg("trajectory"), py::arg("burns") = "",
        py::arg("opm") = "", py::arg("oem") = "",
        "Solve one config; returns (json text, trajectory dict or None, resolved config YAML).");
  m.def("export_point", &export_point, py::arg("table"), py::arg("point"), py::arg("burns"), py::arg("opm"),
        py::arg("oem"), py::arg("epoch"), py::arg("truth"), "A sweep table point's burn table, OPM and OEM.");
  m.def("impulsive", &impulsive, py::arg("name"), py::arg("text"), py::arg("overrides"), py::arg("isp_s"),
        py::arg("times_s"), py::arg("arg_latitudes_rad"), "The impulsive optimum or fixed scheme; returns json text.");
  m.def("isp_trade", &isp_trade, py::arg("name"), py::arg("text"), py::arg("overrides"), py::arg("power_W"),
        py::arg("isp_range_s"), "The payload-maximising Isp at the config's power; returns json text.");
  m.def("free_drift", &free_drift, py::arg("name"), py::arg("text"), py::arg("overrides"),
        "Phi(tf, 0) X0 of the config's planner model: the ROE reached without thrust [m].");
  m.def("sweep_output", &sweep_output, py::arg("path"), "Validate a sweep file; returns its output path.");
  m.def("run_sweep", &run_sweep, py::arg("path"), py::arg("threads"), py::arg("out"), py::arg("resume"),
        py::arg("retry_failed"), py::arg("progress"), py::arg("truth"), py::arg("force"),
        "Run `roeopt sweep`; returns (exit code, captured stdout, captured stderr).");
}
