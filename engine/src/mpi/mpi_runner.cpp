#include "quadmc/mpi/mpi_runner.hpp"

#include <mpi.h>

#include <cstdlib>
#include <iostream>
#include <limits>
#include <stdexcept>

#include "coordinator.hpp"
#include "protocol.hpp"
#include "quadmc/io/fault.hpp"
#include "quadmc/io/sha256.hpp"
#include "quadmc/mpi/wire.hpp"
#include "quadmc/version.hpp"

namespace quadmc::mpi {
namespace {

// MPI_Init_thread .. MPI_Finalize around one run. FUNNELED: the TBB threads never call MPI.
class Session {
 public:
  Session() {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    if (provided < MPI_THREAD_FUNNELED) {
      MPI_Finalize();
      throw std::runtime_error("mpi: the MPI library does not provide MPI_THREAD_FUNNELED");
    }
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  ~Session() { MPI_Finalize(); }
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }

 private:
  int rank_ = 0, size_ = 1;
};

// A worker rank: say hello, then fly each block rank 0 deals with runner::run_batch on all this
// rank's threads, write the block's kept trajectories to the partial file's side directory (a
// filesystem shared with rank 0) and send the rows back, until rank 0 sends an empty block.
void work(const study::Study& s, const runner::RunOptions& o, const std::string& sha) {
  const int threads = runner::resolve_threads(o.threads);
  detail::send_text(0, detail::kHello,
                    std::to_string(threads) + " " + sha + " " + std::string(kGitCommit));
  const runner::SampleFunction fly = runner::sample_function(s, o.interrupt, o.simd);
  const auto partial = runner::partial_path(o.output);
  runner::BatchOptions bo;
  bo.threads = o.threads;
  bo.flush_samples = std::numeric_limits<std::size_t>::max();  // one sink call per block
  bo.flush_seconds = std::numeric_limits<double>::infinity();
  bo.interrupt = o.interrupt;
  runner::set_grouping(bo, s, o.interrupt, o.simd);
  for (;;) {
    const auto block = detail::receive_samples();
    if (block.empty()) return;
    std::vector<io::SampleRows> rows;
    try {
      runner::run_batch(
          block, fly,
          [&](std::span<const io::SampleRows> done) {
            rows.insert(rows.end(), done.begin(), done.end());
          },
          bo, nullptr);
      // Kept trajectories: compressed into their side files here, in parallel with every other
      // rank, rather than on rank 0's one writer thread (docs/cluster.md, the writer's ceiling).
      for (auto& r : rows)
        if (!r.trajectories.empty()) {
          io::PartialFile::write_side_file(partial, r.sample, r.trajectories);
          r.trajectories.clear();
        }
      detail::send(0, detail::kResults, pack(rows));
    } catch (const std::exception& e) {
      detail::send_text(0, detail::kError, e.what());
    }
  }
}

}  // namespace

bool launched_by_mpi() {
  // Open MPI's mpirun, PMIx launchers (Open MPI, srun --mpi=pmix), PMI-1/2 (MPICH's hydra,
  // srun --mpi=pmi2).
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(v)) return true;
  return false;
}

std::optional<runner::RunReport> run_study(const study::Study& s,
                                           const runner::RunOptions& options) {
  Session session;
  io::fault::set_rank(session.rank());  // fault injection: faults for one rank (fault.hpp)
  const std::string sha = io::sha256_hex(s.canonical.dump());
  if (session.rank() != 0) {
    try {
      work(s, options, sha);
    } catch (const std::exception& e) {
      // Rank 0 would wait for this rank forever: end the job (the partial file stays resumable).
      std::cerr << "quadmc run: rank " << session.rank() << ": " << e.what() << "\n";
      MPI_Abort(MPI_COMM_WORLD, 2);
    }
    return std::nullopt;
  }
  detail::Coordinator coordinator(session.size(), sha, runner::partial_path(options.output),
                                  s.outputs.trajectory_samples);
  runner::RunOptions o = options;
  o.batch = [&coordinator](std::span<const std::uint64_t> samples,
                           const runner::SampleFunction& fly, const runner::Sink& sink,
                           const runner::BatchOptions& bo, runner::Progress* progress) {
    return coordinator.run(samples, fly, sink, bo, progress);
  };
  try {
    auto report = runner::run_study(s, o);
    coordinator.release();
    return report;
  } catch (...) {
    coordinator.release();
    throw;
  }
}

}  // namespace quadmc::mpi
