#pragma once
// Each subcommand registers itself on the CLI11 app; the work is done by the engine library.
#include <CLI/CLI.hpp>

namespace quadmc::app {

// Exit codes shared by every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitRunFailures = 1;  // the command ran, some flights failed / mismatched
inline constexpr int kExitBadInput = 2;     // invalid study, arguments or file

void add_version_command(CLI::App& app);

}  // namespace quadmc::app
