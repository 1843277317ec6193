// quadmc run STUDY.json -o NAME.h5: run a study in parallel into a resumable results file.
#include <csignal>
#include <iostream>

#include <thread>

#include "quadmc/flight/lockstep.hpp"

#include "commands.hpp"
#include "quadmc/runner/estimate.hpp"
#include "quadmc/runner/study_runner.hpp"
#ifdef QUADMC_WITH_MPI
#include "quadmc/mpi/mpi_runner.hpp"
#endif

namespace quadmc::app {

using runner::estimate_resources;
using runner::judge;
namespace {

std::atomic<bool> g_interrupted{false};

// First Ctrl-C or SIGTERM: stop cleanly (flush, keep the partial file). A second one kills as
// usual.
extern "C" void on_interrupt(int sig) {
  g_interrupted.store(true);
  std::signal(sig, SIG_DFL);
}

struct RunArgs {
  std::string study, output, shard = "0/1", progress = "auto", simd;
  int threads = 0;
  bool resume = false, force = false, allow_large = false;
  std::size_t flush_every = 64;
};

int run(const RunArgs& a, const std::string& command_line) {
  study::ParseOptions po;
  po.allow_large = a.allow_large;
  study::Study s;
  try {
    s = study::load_study(a.study, po);
  } catch (const study::ValidationError& e) {
    std::cerr << "quadmc run: " << a.study << " is not a valid study:\n" << e.what() << "\n";
    return kExitBadInput;
  }
  runner::RunOptions o;
  try {
    o.simd = flight::choose_simd(a.simd);  // a bad --simd or QUADMC_SIMD, before anything flies
  } catch (const std::invalid_argument& e) {
    std::cerr << "quadmc run: --simd: " << e.what() << "\n";
    return kExitBadInput;
  }
  // Study warnings and the resource check of `validate` (estimate.hpp), before anything flies.
  for (const auto& w : s.warnings)
    std::cerr << "warning: " << w.pointer << ": " << w.message << "\n";
  {
    const unsigned threads = a.threads > 0 ? static_cast<unsigned>(a.threads)
                                           : std::max(1u, std::thread::hardware_concurrency());
    const auto verdict =
        judge(s, estimate_resources(s, threads), a.allow_large || s.sampling.allow_large, false);
    for (const auto& w : verdict.warnings) std::cerr << "warning: " << w << "\n";
    if (!verdict.errors.empty()) {
      for (const auto& m : verdict.errors)
        std::cerr << "quadmc run: " << a.study << ": " << m << "\n";
      return kExitBadInput;
    }
  }
  o.output = a.output;
  o.threads = a.threads;
  o.resume = a.resume;
  o.force = a.force;
  o.shard = runner::parse_shard(a.shard);
  o.progress = runner::parse_progress_mode(a.progress);
  o.flush_samples = a.flush_every;
  o.interrupt = &g_interrupted;
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
#ifdef QUADMC_WITH_MPI
  // Under mpirun/srun: one study over every rank (docs/cluster.md); rank 0 reports.
  const auto report = mpi::launched_by_mpi() ? mpi::run_study(s, o) : runner::run_study(s, o);
#else
  const std::optional<runner::RunReport> report = runner::run_study(s, o);
#endif
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  if (!report) return kExitOk;  // an MPI worker rank
  const auto& r = *report;
  if (r.interrupted) {
    std::cerr << "quadmc run: interrupted; finished samples are saved in " << r.partial.string()
              << "\nresume with:\n  " << command_line << " --resume\n";
    return 130;
  }
  std::cerr << "wrote " << a.output << " (" << plural(r.samples_total, "sample", "samples") << ", "
            << plural(r.runs_failed, "failed run", "failed runs") << ")\n";
  if (r.runs_failed) {
    std::cerr << "quadmc run: " << plural(r.runs_failed, "run", "runs")
              << " did not fly the whole scenario; see `quadmc info " << a.output << "`\n";
    return kExitRunFailures;
  }
  return kExitOk;
}

}  // namespace

void add_run_command(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  auto* cmd = app.add_subcommand("run", "Run a study into an HDF5 results file");
  cmd->footer(R"(Examples:
  quadmc run studies/paper-table1.json -o results/paper-table1.h5
  quadmc run studies/factor-ablation.json -o results/ablation.h5 --threads 2 --progress lines
  quadmc run studies/factor-ablation.json -o results/ablation.h5 --resume     # after Ctrl-C or a crash
  quadmc run STUDY.json -o part0.h5 --shard 0/2 ; quadmc run STUDY.json -o part1.h5 --shard 1/2
  quadmc merge part0.h5 part1.h5 -o all.h5

Results are written to NAME.h5.partial and renamed to NAME.h5 when complete. Exit status:
0 all runs flew the whole scenario, 1 some runs failed (recorded in the file), 2 bad input or
the results could not be written (disk full: the partial file is kept, free space and --resume;
another run holds the output: its pid and host are named), 130 interrupted by Ctrl-C or SIGTERM
(resume with --resume).)");
  cmd->add_option("study", args->study, "Study file (JSON)")->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", args->output, "Results file to write (NAME.h5)")->required();
  cmd->add_option("--threads", args->threads, "Worker threads (0: all cores)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--resume", args->resume, "Continue NAME.h5.partial: run only missing samples");
  cmd->add_flag("--force", args->force, "Replace an existing NAME.h5 or NAME.h5.partial");
  cmd->add_option("--progress", args->progress, "auto | bar | lines | none")
      ->check(CLI::IsMember({"auto", "bar", "lines", "none"}));
  cmd->add_option("--shard", args->shard,
                  "K/N: run only samples with sample % N == K (merge the shards afterwards)");
  cmd->add_option("--flush-every", args->flush_every,
                  "Write finished samples to disk every N samples (and every 5 s)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--allow-large", args->allow_large, "Allow studies above the run-count limit");
  cmd->add_option("--simd", args->simd,
                  "Flight path: scalar (one run at a time) | sse2 | avx2 | avx512 (lockstep "
                  "batches; default: QUADMC_SIMD, else the widest this CPU runs). Same results")
      ->check(CLI::IsMember({"scalar", "sse2", "avx2", "avx512"}));
  cmd->callback([args, cmd] {
    std::string line = "quadmc run " + args->study + " -o " + args->output;
    if (args->shard != "0/1") line += " --shard " + args->shard;
    if (args->threads) line += " --threads " + std::to_string(args->threads);
    if (args->allow_large) line += " --allow-large";
    (void)cmd;
    const int rc = run(*args, line);
    if (rc != kExitOk) throw CLI::RuntimeError(rc);
  });
}

}  // namespace quadmc::app
