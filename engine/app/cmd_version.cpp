#include <iostream>

#include "commands.hpp"
#include "quadmc/version.hpp"

namespace quadmc::app {

void add_version_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("version", "Print the engine version and git commit");
  cmd->callback([] { std::cout << "quadmc " << kEngineVersion << " (" << kGitCommit << ")\n"; });
}

}  // namespace quadmc::app
