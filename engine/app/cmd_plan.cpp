// quadmc plan STUDY.json [--csv]: the sampled parameter table, one row per sample.
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "quadmc/study/study.hpp"

namespace quadmc::app {

namespace {

// Shortest text that reads back to the same double.
std::string exact(double x) {
  char buf[32];
  for (int prec = 1; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  return buf;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

void add_plan_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("plan", "Print the sampled parameter table of a study");
  cmd->footer(R"(Examples:
  quadmc plan studies/wind-sweep.json              # tab-separated, one row per sample
  quadmc plan studies/sensitivity.json --csv > samples.csv

Columns: sample_id (for the morris design then trajectory and step: sample = trajectory (k + 1) +
step, k random parameters), then one per parameter in the listed order. Grid and choice parameters whose
values are not all numbers show the 0-based index of the value. Warnings go to stderr.
Reference: docs/studies.md.)");
  struct Options {
    std::string path;
    bool csv = false;
    bool allow_large = false;
  };
  auto opt = std::make_shared<Options>();
  cmd->add_option("study", opt->path, "Study file (JSON)")->required();
  cmd->add_flag("--csv", opt->csv, "Comma-separated: sample_id, then one column per parameter");
  cmd->add_flag("--allow-large", opt->allow_large, "Accept a study above the run limit");
  cmd->callback([opt] {
    study::Study s;
    try {
      s = study::load_study(opt->path, {study::ParseOptions{}.max_runs, opt->allow_large});
    } catch (const study::ValidationError& e) {
      std::cerr << "quadmc plan: " << opt->path << ": "
                << plural(e.issues.size(), "error", "errors") << "\n";
      for (const auto& i : e.issues)
        std::cerr << "  " << (i.pointer.empty() ? "(file)" : i.pointer) << ": " << i.message
                  << "\n";
      throw CLI::RuntimeError(kExitBadInput);
    }
    for (const auto& w : s.warnings)
      std::cerr << "warning: " << w.pointer << ": " << w.message << "\n";
    const char* sep = opt->csv ? "," : "\t";
    const bool morris = s.sampling.design == study::DesignKind::morris;
    const std::uint64_t points = s.random_parameters.size() + 1;  // per Morris trajectory
    std::cout << "sample_id";
    if (morris) std::cout << sep << "trajectory" << sep << "step";
    for (const auto& p : s.parameters) std::cout << sep << (opt->csv ? csv_field(p.name) : p.name);
    std::cout << "\n";
    for (std::uint64_t k = 0; k < s.sample_count(); ++k) {
      std::cout << k;
      if (morris) std::cout << sep << k / points << sep << k % points;
      for (double v : study::sample_values(s, k)) std::cout << sep << exact(v);
      std::cout << "\n";
    }
  });
}

}  // namespace quadmc::app
