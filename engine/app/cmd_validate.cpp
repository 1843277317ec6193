// quadmc validate STUDY.json: check a study file and print its plan (or every error, exit 2).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <thread>

#include "commands.hpp"
#include "quadmc/flight/flight.hpp"
#include "quadmc/study/study.hpp"

namespace quadmc::app {

namespace {

// Wall time of one flight of the study's sample 0 in its most expensive variant (most factors
// on), scaled to the full duration if the scenario is longer than 30 s: a per-run estimate on
// this machine (one thread).
double estimate_run_seconds(const study::Study& s, double& simulated, std::string& status) {
  FlightConfig cfg = study::config_for_sample(s, 0);
  const auto cost = [](const Factors& f) {
    return int(f.gyro) + int(f.centripetal) + int(f.drag) + int(f.wind) + int(f.rotor_inertia);
  };
  const auto& v = *std::max_element(
      s.variants.begin(), s.variants.end(),
      [&](const auto& a, const auto& b) { return cost(a.factors) < cost(b.factors); });
  simulated = std::min(cfg.scenario.duration, 30.0);
  const double full = cfg.scenario.duration;
  cfg.scenario.duration = simulated;
  random::Stream turbulence(s.seed, 0, random::Purpose::turbulence);
  const auto t0 = std::chrono::steady_clock::now();
  const auto outcome = flight::fly(cfg, v.factors, &turbulence, {});
  status = v.name + ": " + flight::kStatusNames[static_cast<int>(outcome.status)];
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return wall * full / simulated;
}

std::string human_seconds(double s) {
  char buf[64];
  if (s < 120)
    std::snprintf(buf, sizeof buf, "%.3g s", s);
  else if (s < 7200)
    std::snprintf(buf, sizeof buf, "%.3g min", s / 60);
  else
    std::snprintf(buf, sizeof buf, "%.3g h", s / 3600);
  return buf;
}

}  // namespace

void print_plan(const study::Study& s, std::ostream& out) {
  out << "study: " << s.name << "\n";
  if (!s.description.empty()) out << "description: " << s.description << "\n";
  out << "seed: " << s.seed << "\n";
  const char* design = study::kDesignNames[static_cast<int>(s.sampling.design)];
  out << "samples: " << s.sample_count() << " = " << s.grid_points() << " grid point(s) x "
      << s.design_rows() << " row(s) of the " << design
      << " design (samples = " << s.sampling.samples << ")\n";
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
  out << "\nrun time limit: " << s.outputs.run_time_limit_s << " s per run\n";
}

void add_validate_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("validate", "Check a study file and print its plan");
  struct Options {
    std::string path;
    bool allow_large = false;
    std::uint64_t max_runs = study::ParseOptions{}.max_runs;
    bool estimate = true;
    bool canonical = false;
  };
  auto opt = std::make_shared<Options>();
  cmd->add_option("study", opt->path, "Study file (JSON)")->required();
  cmd->add_flag("--allow-large", opt->allow_large,
                "Accept more runs than --max-runs (same as sampling.allow_large)");
  cmd->add_option("--max-runs", opt->max_runs, "Run count above which --allow-large is needed")
      ->capture_default_str();
  cmd->add_flag("!--no-estimate", opt->estimate, "Do not time a test flight");
  cmd->add_flag("--canonical", opt->canonical,
                "Print only the canonical study JSON (every config field, defaults filled)");
  cmd->callback([opt] {
    study::Study s;
    try {
      s = study::load_study(opt->path, {opt->max_runs, opt->allow_large});
    } catch (const study::ValidationError& e) {
      std::cerr << "quadmc validate: " << opt->path << ": " << e.issues.size() << " error(s)\n";
      for (const auto& i : e.issues)
        std::cerr << "  " << (i.pointer.empty() ? "(file)" : i.pointer) << ": " << i.message
                  << "\n";
      throw CLI::RuntimeError(kExitBadInput);
    }
    if (opt->canonical) {
      std::cout << s.canonical.dump(2) << "\n";
      return;
    }
    std::cout << opt->path << ": valid\n";
    print_plan(s, std::cout);
    if (opt->estimate) {
      double simulated = 0;
      std::string status;
      const double per_run = estimate_run_seconds(s, simulated, status);
      const unsigned threads = std::max(1u, std::thread::hardware_concurrency());
      std::cout << "estimate: " << human_seconds(per_run) << " per run (timed a " << simulated
                << " s flight of sample 0 here, " << status << "), about "
                << human_seconds(per_run * static_cast<double>(s.run_count()) / threads)
                << " for all runs on " << threads << " thread(s)\n";
    }
  });
}

}  // namespace quadmc::app
