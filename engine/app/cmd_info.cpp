// quadmc info RESULTS.h5: what is in a results file.
#include <iostream>

#include "commands.hpp"
#include "quadmc/io/durable.hpp"
#include "quadmc/io/results.hpp"
#include "quadmc/runner/info.hpp"

namespace quadmc::app {

void add_info_command(CLI::App& app) {
  auto file = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand(
      "info", "Print a results file's study, run and status counts, and per-variant means");
  cmd->footer(R"(Examples:
  quadmc info results/paper-table1.h5
  quadmc info results/ablation.h5.partial      # an interrupted run: what is done so far)");
  cmd->add_option("results", *file, "Results file (.h5 or .h5.partial)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->callback([file] {
    const std::string suffix = ".partial";
    const std::string& f = *file;
    if (f.size() > suffix.size() && f.compare(f.size() - suffix.size(), suffix.size(), suffix) == 0)
      if (const auto who = io::OutputLock::holder(f.substr(0, f.size() - suffix.size()));
          !who.empty())
        std::cerr << "note: " << f << " is being written by a running quadmc (" << who << ")\n";
    io::probe_results(f);
    runner::print_info(io::read_results(f), std::cout);
  });
}

}  // namespace quadmc::app
