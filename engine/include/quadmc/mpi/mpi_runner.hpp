#pragma once
// `quadmc run` over MPI (docs/cluster.md): one study, many ranks, one results file equal bit for
// bit (every dataset but wall_time_s) to the single-machine file.
//
// Rank 0 runs runner::run_study -- the same checks, partial file, progress, summary and final
// rename -- with a batch function that hands blocks of samples out on demand (a rank asks for the
// next block when it returns one, so ranks with cheap, early-failing flights take more) and writes
// what comes back through the runner's sink; it flies blocks on its own cores too. The other
// ranks fly their blocks with runner::run_batch on all their cores. Only rank 0 touches the file,
// prints progress or the summary. Rows are written by run_id, so the order in which blocks come
// back changes nothing on disk.

#include <optional>

#include "quadmc/runner/study_runner.hpp"
#include "quadmc/study/study.hpp"

namespace quadmc::mpi {

// True when an MPI launcher (mpirun/mpiexec of Open MPI or MPICH, srun) started this process,
// read from the environment: a plain `quadmc run` never initialises MPI.
bool launched_by_mpi();

// Initialises MPI, runs the study across MPI_COMM_WORLD, finalises MPI. Rank 0 returns its
// report (and throws what run_study throws, after releasing the other ranks); the other ranks
// return std::nullopt. `options.threads` applies to every rank.
std::optional<runner::RunReport> run_study(const study::Study& s,
                                           const runner::RunOptions& options);

}  // namespace quadmc::mpi
