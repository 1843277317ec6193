// quadmc rerun RESULTS.h5 --sample K: replay one sample exactly and keep its trajectories.
#include <iostream>

#include "commands.hpp"
#include "quadmc/config/numerics.hpp"
#include "quadmc/runner/rerun.hpp"

namespace quadmc::app {

void add_rerun_command(CLI::App& app) {
  struct Args {
    std::string results, output, csv, variant;
    std::uint64_t sample = 0;
    int decimation = 1;
    bool force = false;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "rerun",
      "Fly one sample again from a results file, check its metrics (bit for bit under the same "
      "numerics version), and "
      "write its full trajectories");
  cmd->footer(R"(Examples:
  quadmc rerun results/paper-table1.h5 --sample 0 -o sample0.h5 --csv sample0/
  quadmc rerun results/ablation.h5 --sample 17 --variant gyro+drag -o s17.h5

The study is rebuilt from the canonical JSON stored in the file. The reference variant is flown
too whenever difference metrics need it. Exit status 1 (naming each metric) when any stored
metric or status differs from the rerun: bit for bit for a file of this engine's numerics
version, within a documented tolerance (and saying so) for a file of another numerics version
(schemas/results.md, "Numerics policy").)");
  cmd->add_option("results", a->results, "Results file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--sample", a->sample, "Sample index K")->required();
  cmd->add_option("--variant", a->variant, "Only this variant (default: all)");
  cmd->add_option("-o,--output", a->output, "File for the trajectories (results layout)")
      ->required();
  cmd->add_option("--csv", a->csv, "Also write one CSV per variant into this directory");
  cmd->add_option("--decimation", a->decimation, "Keep every N-th integrator step (default 1)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--force", a->force, "Replace an existing output");
  cmd->callback([a] {
    runner::RerunOptions o;
    o.sample = a->sample;
    if (!a->variant.empty()) o.variant = a->variant;
    o.output = a->output;
    if (!a->csv.empty()) o.csv_dir = a->csv;
    o.decimation = a->decimation;
    o.force = a->force;
    const auto r = runner::rerun(a->results, o);
    if (!r.bit_exact)
      std::cout << "NOTE: " << a->results << " was written by numerics version "
                << r.stored_numerics << "; this engine is numerics version " << kNumericsVersion
                << ". Metrics are compared within a relative tolerance of "
                << runner::kCrossNumericsRelative << " (absolute " << runner::kCrossNumericsAbsolute
                << "), not bit for bit (schemas/results.md, \"Numerics policy\").\n";
    for (const auto& m : r.mismatches) std::cout << "MISMATCH " << m << "\n";
    std::cout << "sample " << a->sample << ": " << plural(r.compared.size(), "variant", "variants")
              << " compared, "
              << (!r.mismatches.empty() ? plural(r.mismatches.size(), "difference", "differences")
                  : r.bit_exact         ? "every metric identical bit for bit"
                                        : "every metric within the cross-numerics tolerance")
              << "; trajectories in " << a->output << "\n";
    if (!r.mismatches.empty()) throw CLI::RuntimeError(kExitRunFailures);
  });
}

}  // namespace quadmc::app
