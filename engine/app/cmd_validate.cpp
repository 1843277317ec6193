// quadmc validate STUDY.json: check a study file and print its plan (or every error, exit 2).
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <thread>

#include "commands.hpp"
#include "quadmc/runner/estimate.hpp"
#include "quadmc/study/study.hpp"

namespace quadmc::app {

using runner::Estimate;
using runner::estimate_resources;
using runner::estimate_study;
using runner::human_bytes;
using runner::human_seconds;
using runner::judge;

namespace {

std::string percent(double f) {
  char buf[32];
  std::snprintf(buf, sizeof buf, f >= 0.01 ? "%.0f %%" : "%.2g %%", 100 * f);
  return buf;
}

// The Morris design: r, p, delta and, with a pool, the spread won by the optimisation.
void print_morris(const study::Study& s, std::ostream& out) {
  const auto& m = s.sampling.morris;
  const std::size_t k = s.random_parameters.size();
  const std::uint64_t r = s.sampling.samples;
  const unsigned step = study::morris_step(m.levels);
  out << "morris: " << plural(r, "trajectory", "trajectories") << " of k + 1 = " << k + 1
      << " points, p = " << m.levels << " levels, delta = " << step << "/" << m.levels - 1
      << " (grid steps of " << step << " levels)\n";
  if (m.pool <= r) {
    out << "morris optimisation: none (no pool of candidates larger than r)\n";
    return;
  }
  auto spread = [&](const std::vector<std::uint64_t>& which) {
    std::vector<std::vector<std::uint32_t>> set;
    for (const auto t : which) set.push_back(study::morris_trajectory(s.seed, k, m.levels, t));
    return study::morris_spread(set, k, m.levels);
  };
  std::vector<std::uint64_t> first(r);
  for (std::uint64_t t = 0; t < r; ++t) first[t] = t;
  char buf[160];
  std::snprintf(buf, sizeof buf, "spread %.6g (the first %llu candidates: %.6g)",
                spread(study::morris_selection(s.seed, k, m, r)),
                static_cast<unsigned long long>(r), spread(first));
  out << "morris optimisation: the " << r << " most spread of " << m.pool
      << " candidates (Campolongo et al. 2007, greedy), " << buf << "\n";
}

}  // namespace

void print_plan(const study::Study& s, std::ostream& out) {
  out << "study: " << s.name << "\n";
  if (!s.description.empty()) out << "description: " << s.description << "\n";
  out << "seed: " << s.seed << "\n";
  const char* design = study::kDesignNames[static_cast<int>(s.sampling.design)];
  out << "samples: " << s.sample_count() << " = "
      << plural(s.grid_points(), "grid point", "grid points") << " x "
      << plural(s.design_rows(), "row", "rows") << " of the " << design
      << " design (samples = " << s.sampling.samples << ")\n";
  if (s.sampling.design == study::DesignKind::morris) print_morris(s, out);
  out << "variants: " << s.variants.size()
      << " (reference: " << s.variants[s.reference_variant].name << ")\n";
  for (std::size_t i = 0; i < s.variants.size(); ++i)
    out << "  " << i << " " << s.variants[i].name << "\n";
  out << "runs: " << s.run_count() << " (run id = sample * " << s.variants.size()
      << " + variant)\n";
  out << "parameters: " << s.parameters.size() << "\n";
  for (const auto& p : s.parameters) out << "  " << p.describe() << "\n";
  out << "trajectories: ";
  if (s.outputs.trajectory_samples.empty()) {
    out << "none";
  } else {
    for (std::size_t i = 0; i < s.outputs.trajectory_samples.size(); ++i)
      out << (i ? ", " : "samples ") << s.outputs.trajectory_samples[i];
    out << ", every " << s.outputs.trajectory_decimation << " integrator step(s)";
  }
  out << "\nmetrics: ";
  if (s.outputs.metrics.empty()) out << "all";
  for (std::size_t i = 0; i < s.outputs.metrics.size(); ++i)
    out << (i ? ", " : "") << s.outputs.metrics[i];
  // The base's windows (docs/metrics.md, "Windows"); a parameter may vary them per sample.
  const auto& w = s.base.metrics;
  const double hover_end = s.base.scenario.maneuver_start;
  out << "\nmetric windows: integrals from " << w.window_start << " s; hover metrics over ["
      << std::max(w.window_start, w.hover_window_start) << ", " << hover_end
      << ") s; rms_velocity_error from "
      << std::max(w.window_start, s.base.scenario.maneuver_start + w.maneuver_skip) << " s";
  out << "\nrun time limit: " << s.outputs.run_time_limit_s << " s per run\n";
}

void print_warnings(const study::Study& s, std::ostream& out) {
  for (const auto& w : s.warnings) out << "warning: " << w.pointer << ": " << w.message << "\n";
}

void add_validate_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("validate", "Check a study file and print its plan");
  cmd->footer(R"(Examples:
  quadmc validate studies/smoke.json                 # plan, warnings, time/memory/disk estimate
  quadmc validate my-study.json --no-estimate        # plan only (no test flights)
  quadmc validate my-study.json --canonical > run.json   # the study as run, every field explicit
  quadmc validate big.json --max-runs 1000000 --allow-large

Every error is listed with its JSON pointer in the study file (exit 2). Warnings (exit 0) name
parameters that cannot change any flight and configs that will fly badly; `quadmc run` repeats
them. The estimate times a few short flights of the first, middle and last samples through the
runner (about 2 s at most, whatever the study) and scales them; it refuses a study that needs
more memory or disk than this machine has unless --allow-large is given.
Reference: docs/studies.md, docs/config.md, schemas/study.schema.json.)");
  struct Options {
    std::string path;
    bool allow_large = false;
    std::uint64_t max_runs = study::ParseOptions{}.max_runs;
    bool no_estimate = false;
    bool canonical = false;
    bool warnings_json = false;
    unsigned threads = 0;
  };
  auto opt = std::make_shared<Options>();
  cmd->add_option("study", opt->path, "Study file (JSON)")->required();
  cmd->add_flag("--allow-large", opt->allow_large,
                "Accept more runs than --max-runs (same as sampling.allow_large), and more "
                "memory or disk than this machine has");
  cmd->add_option("--max-runs", opt->max_runs, "Run count above which --allow-large is needed")
      ->capture_default_str();
  cmd->add_flag("--no-estimate", opt->no_estimate,
                "Do not time test flights (memory and disk are still estimated)");
  cmd->add_option("--threads", opt->threads, "Threads the estimate assumes (0: all cores)");
  cmd->add_flag("--canonical", opt->canonical,
                "Print only the canonical study JSON, indented (every config field, defaults "
                "filled)");
  cmd->add_flag("--warnings-json", opt->warnings_json,
                "Print only the warnings as a JSON array of {pointer, message} (for tools)");
  cmd->callback([opt] {
    study::Study s;
    try {
      s = study::load_study(opt->path, {opt->max_runs, opt->allow_large});
    } catch (const study::ValidationError& e) {
      std::cerr << "quadmc validate: " << opt->path << ": "
                << plural(e.issues.size(), "error", "errors") << "\n";
      for (const auto& i : e.issues)
        std::cerr << "  " << (i.pointer.empty() ? "(file)" : i.pointer) << ": " << i.message
                  << "\n";
      throw CLI::RuntimeError(kExitBadInput);
    }
    if (opt->canonical) {
      std::cout << s.canonical.dump(2) << "\n";
      return;
    }
    if (opt->warnings_json) {
      nlohmann::json w = nlohmann::json::array();
      for (const auto& i : s.warnings)
        w.push_back({{"pointer", i.pointer}, {"message", i.message}});
      std::cout << w.dump(2) << "\n";
      return;
    }
    std::cout << opt->path << ": valid\n";
    print_plan(s, std::cout);
    print_warnings(s, std::cout);
    const unsigned threads =
        opt->threads ? opt->threads : std::max(1u, std::thread::hardware_concurrency());
    Estimate e;
    try {
      e = opt->no_estimate ? estimate_resources(s, threads) : estimate_study(s, threads);
    } catch (const std::exception& ex) {
      std::cerr << "quadmc validate: " << opt->path << ": sample 0 cannot be flown: " << ex.what()
                << "\n";
      throw CLI::RuntimeError(kExitBadInput);
    }
    if (!opt->no_estimate) {
      std::cout << "estimate: " << human_seconds(e.per_run_s) << " per run, about "
                << human_seconds(e.total_s) << " for all " << s.run_count() << " runs on "
                << plural(e.threads, "thread", "threads") << " (timed "
                << plural(static_cast<std::uint64_t>(e.timed_samples), "sample", "samples") << " x "
                << plural(s.variants.size(), "variant", "variants") << " here, each flight cut to "
                << percent(e.timed_fraction) << " of its duration"
                << (e.probe_cut ? "; flights are very slow, the rate probe was cut" : "") << ")\n";
    }
    std::cout << "memory: about " << human_bytes(e.memory_bytes) << " with "
              << plural(e.threads, "thread", "threads") << " (" << human_bytes(e.memory_available)
              << " available); disk: about " << human_bytes(e.disk_bytes) << " ("
              << human_bytes(e.disk_available) << " free here)\n";
    const auto verdict = judge(s, e, opt->allow_large || s.sampling.allow_large, !opt->no_estimate);
    for (const auto& w : verdict.warnings) std::cout << "warning: " << w << "\n";
    if (!verdict.errors.empty()) {
      std::cerr << "quadmc validate: " << opt->path << ": "
                << plural(verdict.errors.size(), "error", "errors") << "\n";
      for (const auto& m : verdict.errors) std::cerr << "  (resources): " << m << "\n";
      throw CLI::RuntimeError(kExitBadInput);
    }
  });
}

}  // namespace quadmc::app
