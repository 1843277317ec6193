#pragma once
// Several runs of one flight configuration flown in lockstep (docs/performance.md, "Lockstep"):
// their states side by side (structure of arrays) and each RK4 step computed for all of them at
// once by a kernel built for SSE2, AVX2 and AVX-512 and chosen at run time. Each run keeps its
// own factors, observers, limits and status; a run that fails stops being observed and its lane
// is reset to a resting state, the others go on.
//
// Runs of several configurations (the samples of a study) may share a batch, each lane with its
// own configuration values. Every run's outcome and every sample its observers see equal, bit for
// bit, what flight::fly gives for that run alone with a fresh copy of the same turbulence stream,
// whatever its lane, the batch width, the instruction set and the other runs
// (tests/engine/flight/lockstep_test.cpp). Lane observers (Observer::lane_kind, the runner's
// metrics) are handed the batch's arrays after each step instead, the same values
// (lane_observer_test.cpp). Only the RK4 integrator is batched; dopri5 runs are flown one by one
// with flight::fly.

#include <span>
#include <string>
#include <vector>

#include "quadmc/config/params.hpp"
#include "quadmc/flight/flight.hpp"
#include "quadmc/random/stream.hpp"

namespace quadmc::flight {

// Which flight path to use: scalar (flight::fly one run at a time) or the lockstep kernel built
// for an instruction set.
enum class Simd { scalar, sse2, avx2, avx512 };
inline constexpr const char* kSimdNames[] = {"scalar", "sse2", "avx2", "avx512"};

// Whether this CPU can run the kernel built for `s` (scalar and sse2: always).
bool simd_supported(Simd s);
// "scalar", "sse2", "avx2", "avx512"; throws std::invalid_argument naming them otherwise.
Simd parse_simd(const std::string& name);
const char* simd_name(Simd s);
// The default level: the environment variable QUADMC_SIMD, else the widest this CPU supports
// (worked out once; nothing changes it). A level the CPU cannot run is refused
// (std::invalid_argument). Callers choose their own and pass it down (RunOptions::simd).
Simd simd_level();
// `name` (a --simd flag) if not empty, else simd_level(); refused as simd_level refuses.
Simd choose_simd(const std::string& name);
// Lanes per batch of each level's kernel (2, 4, 8; scalar 1).
int simd_lanes(Simd s);

// Doubles a configuration whose runs fly in several batches keeps per integrator step for the
// later batches: the gust speed at the kernel's three stage times and the desired velocity (its
// turbulence draws, model::turbulence::kNormalsPerStep, come on top when turbulent).
inline constexpr int kSharedPathPerStep = 6;

// Runs per batch fly_lockstep uses for `cfg` at `simd` with lanes = 0 (1: one by one).
int lockstep_lanes(const FlightConfig& cfg, Simd simd);

struct LockstepRun {
  Factors factors;
  std::span<Observer* const> observers;
  Limits limits;
};

// Fly every run of `runs` on `cfg`, each with a fresh copy of `turbulence` (null: only allowed
// when the configuration has no turbulence), in batches of `lanes` runs (0: simd_lanes(simd); 1, 2,
// 4 or 8 otherwise) taken in order: a run's batch is over before the next batch starts, so an
// observer of a later run may read what an earlier one recorded (the reference track). Never
// throws; outcomes in the order of `runs`.
std::vector<Outcome> fly_lockstep(const FlightConfig& cfg, std::span<const LockstepRun> runs,
                                  const random::Stream* turbulence, Simd simd = simd_level(),
                                  int lanes = 0);

// The runs of one configuration (a sample of a study), flown as fly_lockstep flies them.
struct LockstepGroup {
  const FlightConfig* cfg = nullptr;
  std::span<const LockstepRun> runs;
  const random::Stream* turbulence = nullptr;
};

// Fly several groups, their runs packed into batches in order (group by group, each group's runs
// in their order), so that a batch holds runs of several groups when a group has fewer runs than
// lanes. Runs of two groups share a batch only when their step size, step count, control rate,
// motor model and turbulence switch agree; otherwise the batch ends early. Each run equals, bit
// for bit, what fly_lockstep and flight::fly give it alone. A group whose configuration cannot
// be flown gets errors, the others fly. Never throws; outcomes[g][i] is run i of group g, and
// Outcome::batch_runs says how many runs its batch held.
std::vector<std::vector<Outcome>> fly_lockstep(std::span<const LockstepGroup> groups,
                                               Simd simd = simd_level(), int lanes = 0);

}  // namespace quadmc::flight
