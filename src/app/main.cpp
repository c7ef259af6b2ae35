// roeopt: fuel-optimal low-thrust ROE manoeuvres by indirect methods.
#include <cstdlib>
#include <exception>
#include <iostream>
#include <map>
#include <stdexcept>
#include <string>

#include "app/commands.hpp"
#include "io/sweep_table.hpp"
#include "roeopt_version.hpp"

namespace {

// Test hook: ROEOPT_INJECT_FAULT=exception | unknown-exception makes the chosen
// subcommand throw before it starts, so that tests/cli_test.cpp can check the handler
// below for every subcommand without a real bug to trigger it.
void inject_fault() {
  const char* fault = std::getenv("ROEOPT_INJECT_FAULT");
  if (fault == nullptr) return;
  const std::string what = fault;
  if (what == "exception") throw std::logic_error("fault injected by ROEOPT_INJECT_FAULT");
  if (what == "unknown-exception") throw 42;
}

}  // namespace

int main(int argc, char** argv) {
  // The sweep-table reader (io/sweep_table.hpp, read_table), when roeopt is started as it.
  if (const int code = roeopt::run_table_reader_if_asked(argc, argv); code >= 0) return code;
  // Every subcommand maps its expected failures to exit codes itself; anything that still
  // escapes, from a subcommand or from setting up the command line, is a bug: a message
  // and exit 70, never std::terminate's abort.
  std::string where = "roeopt";
  try {
    CLI::App app{"roeopt: fuel-optimal low-thrust rendezvous and formation flying (ROE, indirect method)"};
    app.require_subcommand(1);
    app.set_version_flag("--version",
                         std::string("roeopt ") + roeopt::version_string + " (" + roeopt::git_commit + ")");
    std::map<std::string, roeopt::app::command_runner> runners;
    runners["solve"] = roeopt::app::register_solve(app);
    runners["impulsive"] = roeopt::app::register_impulsive(app);
    runners["isp-trade"] = roeopt::app::register_isp_trade(app);
    runners["sweep"] = roeopt::app::register_sweep(app);
    runners["merge"] = roeopt::app::register_merge(app);
    runners["inspect"] = roeopt::app::register_inspect(app);
    runners["export"] = roeopt::app::register_export(app);
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      const int code = app.exit(e);
      // CLI11 returns 0 for --help/--version; every real usage error is exit 2.
      return code == 0 ? 0 : roeopt::app::exit_usage;
    }
    for (auto* sub : app.get_subcommands()) {
      auto it = runners.find(sub->get_name());
      if (it == runners.end()) continue;
      where = "roeopt " + sub->get_name();
      inject_fault();
      return it->second();
    }
    return roeopt::app::exit_usage;
  } catch (const std::exception& e) {
    std::cerr << where << ": internal error: " << e.what() << "\n";
  } catch (...) {
    std::cerr << where << ": internal error: an exception of unknown type\n";
  }
  std::cerr << "(this is a bug in roeopt " << roeopt::version_string << " (" << roeopt::git_commit
            << "); any sweep journal is kept and resumable)\n";
  return roeopt::app::exit_internal;
}
