// roeopt: fuel-optimal low-thrust ROE manoeuvres by indirect methods.
#include <iostream>
#include <map>

#include "app/commands.hpp"
#include "roeopt_version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"roeopt: fuel-optimal low-thrust rendezvous and formation flying (ROE, indirect method)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("roeopt ") + roeopt::version_string + " (" + roeopt::git_commit + ")");
  std::map<std::string, roeopt::app::command_runner> runners;
  runners["solve"] = roeopt::app::register_solve(app);
  runners["impulsive"] = roeopt::app::register_impulsive(app);
  runners["sweep"] = roeopt::app::register_sweep(app);
  runners["merge"] = roeopt::app::register_merge(app);
  runners["inspect"] = roeopt::app::register_inspect(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    // CLI11 returns 0 for --help/--version; every real usage error is exit 2.
    return code == 0 ? 0 : roeopt::app::exit_usage;
  }
  for (auto* sub : app.get_subcommands()) {
    auto it = runners.find(sub->get_name());
    if (it != runners.end()) return it->second();
  }
  return roeopt::app::exit_usage;
}
