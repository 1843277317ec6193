#pragma once
// Fault injection for the tests (docs/testing.md, "Fault injection"): the test-only environment
// variable QUADMC_FAULT names one fault and the event it fires at, so a test kills, interrupts or
// stops a run at a chosen point of its work instead of after a guessed delay. The engine reports
// its events here; with QUADMC_FAULT unset every call is one load of a parsed-once flag.
//
//   QUADMC_FAULT=ACTION-at-EVENT:ARG[,rank=R]
//
//   ACTION  kill     SIGKILL this process
//           sigint   raise SIGINT (the run's Ctrl-C handler stops it cleanly)
//           sigterm  raise SIGTERM (as sigint)
//           sigstop  raise SIGSTOP: the process stops, holding its files and locks, until the
//                    test sends SIGCONT or SIGKILL (waitpid(WUNTRACED) sees it stop)
//           meet     (EVENT start only) every flight task waits, for at most 60 s, until ARG
//                    tasks are flying at once; "fault: ARG tasks met" is printed when they do
//   EVENT   point    ARG = N: the N-th durable-file point (renames, removals, flushes; counted
//                    from 1 in this process), or ARG = TEXT: the first point whose description
//                    contains TEXT (e.g. "before rename to r.h5")
//           sample   ARG = K: the K-th flown sample handed to the writing thread by a flight
//                    task (fired on that task's thread: with one thread, a sigint here stops
//                    the run before its next task starts)
//           commit   ARG = K: once K samples' done flags are written to the partial file
//           start    ARG = N: a flight task starting (meet only)
//   rank=R  fire only in the MPI rank R (set_rank; a process outside MPI is rank 0)
//
// A fault fires once. QUADMC_FAULT_TRACE=1 prints every point as "fault point N: where", and
// every commit as "fault commit K", to stderr. A malformed QUADMC_FAULT ends the process with
// exit code 2 and a message naming what was expected.

#include <cstddef>

namespace quadmc::io::fault {

// A durable-file point (durable.cpp, partial.cpp): counted, traced, matched by number or text.
void point(const char* where);
// `n` more samples' done flags written to the partial file (partial.cpp).
void committed(std::size_t n);
// A flight task handed one flown sample to run_batch's writing thread (batch.cpp).
void sample_finished();
// This process's MPI rank, for faults with ",rank=R" (mpi_runner.cpp).
void set_rank(int rank);

// Held while a flight task flies (batch.cpp): the `start` event, and the meet action's count of
// tasks flying at once.
class Task {
 public:
  Task();
  ~Task();
  Task(const Task&) = delete;
  Task& operator=(const Task&) = delete;
};

}  // namespace quadmc::io::fault
