#pragma once
// Each subcommand registers itself on the CLI11 app; the work is done by the engine library.
#include <CLI/CLI.hpp>

#include <cstdint>
#include <string>

namespace quadmc::app {

// Exit codes shared by every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitRunFailures = 1;  // the command ran, some flights failed / mismatched
inline constexpr int kExitBadInput = 2;     // invalid study, arguments or file

// "1 variant", "2 variants": a count with its noun in the right number.
inline std::string plural(std::uint64_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

void add_version_command(CLI::App& app);
void add_validate_command(CLI::App& app);  // cmd_validate.cpp
void add_plan_command(CLI::App& app);      // cmd_plan.cpp
void add_run_command(CLI::App& app);       // cmd_run.cpp
void add_rerun_command(CLI::App& app);     // cmd_rerun.cpp
void add_info_command(CLI::App& app);      // cmd_info.cpp
void add_merge_command(CLI::App& app);     // cmd_merge.cpp

}  // namespace quadmc::app
