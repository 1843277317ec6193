#include "quadmc/flight/lockstep.hpp"

#include <exception>
#include <string>

#include "lockstep/batch.hpp"

namespace quadmc::flight {
namespace {

// Observers hear of the end of their run (on_finish) once its batch is flown (or it failed
// before one); an exception there fails the run.
void finish(const LockstepRun& run, Outcome& o) {
  try {
    for (Observer* obs : run.observers) obs->on_finish(o);
  } catch (const std::exception& e) {
    o.status = Status::error;
    o.message = std::string("observer on_finish: ") + e.what();
  } catch (...) {
    o.status = Status::error;
    o.message = "observer on_finish: unknown exception";
  }
}

// A group that cannot be batched (the scalar level, dopri5): each run a batch of its own at
// width 1, the scalar path. The first run's batch keeps the group's per-step values (its draws,
// gusts and desired velocities) for the others, as for a group that spans several batches.
void fly_one_by_one(lockstep::GroupPlan& p) {
  p.shared = p.group->runs.size() > 1;
  for (std::size_t i = 0; i < p.group->runs.size(); ++i) {
    const lockstep::LaneRun run{&p, i};
    lockstep::fly_batch(std::span<const lockstep::LaneRun>(&run, 1), lockstep::scalar_kernel(), 1);
    finish(p.group->runs[i], p.out[i]);
  }
}

}  // namespace

int lockstep_lanes(const FlightConfig& cfg, Simd simd) {
  const bool batched =
      simd != Simd::scalar && simd_supported(simd) && cfg.integrator.kind == IntegratorKind::rk4;
  return batched ? simd_lanes(simd) : 1;
}

std::vector<std::vector<Outcome>> fly_lockstep(std::span<const LockstepGroup> groups, Simd simd,
                                               int lanes) {
  std::vector<std::vector<Outcome>> out(groups.size());
  for (std::size_t g = 0; g < groups.size(); ++g) out[g].resize(groups[g].runs.size());
  const int B = lanes > 0 ? lanes : simd_lanes(simd);
  const lockstep::Kernel kernel = simd == Simd::scalar || !simd_supported(simd)
                                      ? lockstep::Kernel{}
                                      : lockstep::kernel_of(simd, B);

  // Every group either flown one by one, failed, or planned and its runs laid out in lanes.
  std::vector<lockstep::GroupPlan> plans(groups.size());
  std::vector<lockstep::LaneRun> slots;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    Outcome* o = out[g].data();
    const std::span<const LockstepRun> runs = groups[g].runs;
    const auto fail_all = [&](const std::string& why) {
      for (std::size_t i = 0; i < runs.size(); ++i) {
        o[i].status = Status::error;
        o[i].message = why;
        finish(runs[i], o[i]);
      }
    };
    lockstep::GroupPlan& p = plans[g];
    p.group = &groups[g];
    p.out = o;
    lockstep::plan_group(p);
    if (!p.error.empty()) {
      fail_all(p.error);
      continue;
    }
    if (lockstep_lanes(*groups[g].cfg, simd) <= 1) {  // every kernel level has 2 lanes or more
      fly_one_by_one(p);
      continue;
    }
    if (kernel.step == nullptr) {
      fail_all("lockstep: no kernel of " + std::to_string(B) + " lanes (1, 2, 4 or 8)");
      continue;
    }
    for (std::size_t i = 0; i < runs.size(); ++i) slots.push_back({&p, i});
  }
  // Batches in order: full, or ended early by a group that does not fit the batch's first. A
  // group whose runs land in two batches or more keeps its per-step values for the later ones.
  std::vector<std::size_t> ends;
  for (std::size_t first = 0; first < slots.size();) {
    std::size_t end = first + 1;
    while (end < slots.size() && end - first < static_cast<std::size_t>(B) &&
           slots[first].plan->fits(*slots[end].plan))
      ++end;
    if (end < slots.size() && slots[end].plan == slots[end - 1].plan)
      slots[end].plan->shared = true;
    ends.push_back(end);
    first = end;
  }
  std::size_t first = 0;
  for (const std::size_t end : ends) {
    const std::span<const lockstep::LaneRun> batch(slots.data() + first, end - first);
    lockstep::fly_batch(batch, kernel, B);
    for (const auto& s : batch) finish(s.plan->group->runs[s.run], s.plan->out[s.run]);
    first = end;
  }
  return out;
}

std::vector<Outcome> fly_lockstep(const FlightConfig& cfg, std::span<const LockstepRun> runs,
                                  const random::Stream* turbulence, Simd simd, int lanes) {
  const LockstepGroup group{&cfg, runs, turbulence};
  return std::move(fly_lockstep(std::span<const LockstepGroup>(&group, 1), simd, lanes)[0]);
}

}  // namespace quadmc::flight
