// The metrics' lanes: each step's counting and reference rows lane by lane, then the vector
// arithmetic (metric_lanes.inl) at the widest instruction set this CPU runs, and the lockstep
// batch's LaneObservers over its MetricsAccumulators.
#include "quadmc/runner/metric_lanes.hpp"

#include "metric_lanes_body.hpp"
#include "quadmc/flight/flight.hpp"
#include "quadmc/flight/lockstep.hpp"
#include "quadmc/runner/metrics.hpp"

namespace quadmc::runner::metric_lanes {
static_assert(kRotorCount == kRotors);
namespace {

// Each lane's reference row of the step at its sample index, lane by lane.
template <int B>
void look_up(const Setup<B>& c, const State<B>& st, double t, Step<B>& k) {
  for (int l = 0; l < B; ++l) {
    const ReferenceTrack* ref = c.reference[l];
    const std::size_t i = st.index[l];
    const bool ok = ref && i < ref->size() && ref->row(i)[0] == t;
    k.row[l] = ok ? ref->row(i) : nullptr;
    k.matched[l] = ok ? 1.0 : 0.0;
    k.missing[l] = ref && !ok ? 1.0 : 0.0;  // a reference without this step's row: NaN
    k.any = k.any || ok;
  }
  for (int l = 0; l < B; ++l) {
    if (!k.row[l]) continue;
    if (!k.shared) k.shared = k.row[l];
    if (k.row[l] != k.shared) {
      k.shared = nullptr;
      break;
    }
  }
}

// The step's counting: the sample index and the control period's phase.
template <int B>
void count(State<B>& st, const Setup<B>& c, Step<B>& k) {
  for (int l = 0; l < B; ++l) {
    ++st.index[l];
    k.period_start[l] = st.phase[l] == 0;  // (index - 1) % ratio == 0, counted, not divided
    if (++st.phase[l] == c.ratio[l]) st.phase[l] = 0;
  }
}

// The widest instruction set this CPU runs (the lanes give the same bits on every one).
flight::Simd widest() {
  static const flight::Simd s = flight::simd_supported(flight::Simd::avx512) ? flight::Simd::avx512
                                : flight::simd_supported(flight::Simd::avx2) ? flight::Simd::avx2
                                                                             : flight::Simd::sse2;
  return s;
}

template <int B>
void advance_at(State<B>& st, const Setup<B>& c, const Signals& s, flight::Simd simd) {
  Step<B> k;
  count(st, c, k);
  look_up(c, st, s.t, k);
  switch (simd) {
    case flight::Simd::avx512:
      avx512::advance(st, c, s, k);
      break;
    case flight::Simd::avx2:
      avx2::advance(st, c, s, k);
      break;
    default:
      sse2::advance(st, c, s, k);
      break;
  }
}

}  // namespace

// Width 1 at the baseline: the scalar path's own instruction set.
void start(State<1>& st, const Setup<1>& c, const Signals& s) {
  st = State<1>{};
  Step<1> k;
  look_up(c, st, s.t, k);
  sse2::start(st, c, s, k);
}
void advance(State<1>& st, const Setup<1>& c, const Signals& s) {
  advance_at(st, c, s, flight::Simd::sse2);
}

struct Access {
  static State<1>& state(MetricsAccumulator& m) { return m.state_; }
  static const Setup<1>& setup(const MetricsAccumulator& m) { return m.setup_; }
};

namespace {

// A batch's accumulators: their states side by side while the batch flies, each given back at
// release.
template <int B>
class Lanes final : public flight::LaneObservers {
 public:
  explicit Lanes(std::span<flight::Observer* const> lanes) : simd_(widest()) {
    for (int l = 0; l < B; ++l) {
      acc_[l] = static_cast<MetricsAccumulator*>(lanes[static_cast<std::size_t>(l)]);
      if (!acc_[l]) {
        setup_.ratio[l] = 1;  // a lane nobody reads
        continue;
      }
      copy_lane(Access::setup(*acc_[l]), 0, setup_, l);
      copy_lane(Access::state(*acc_[l]), 0, state_, l);
    }
  }
  void on_step(const flight::LaneStep& s) override {
    namespace idx = model::idx;
    double tilt[B];
    for (int l = 0; l < B; ++l)
      tilt[l] =
          cos_tilt(s.state[(idx::attitude + 1) * B + l], s.state[(idx::attitude + 3) * B + l]);
    Signals sig;
    sig.t = s.t;
    sig.position = s.state + idx::position * B;
    sig.velocity_inertial = s.velocity_inertial;
    sig.euler = s.euler;
    sig.rotor_speed = s.state + idx::rotor_speed * B;
    sig.rotor_speed_cmd = s.rotor_speed_cmd;
    sig.motor_voltage = s.motor_voltage;
    sig.motor_current = s.motor_current;
    sig.desired_velocity = s.desired_velocity;
    sig.cos_tilt = tilt;
    sig.maneuvering = s.maneuvering;
    sig.voltage_saturated = s.voltage_saturated;
    advance_at(state_, setup_, sig, simd_);
  }
  void release(int lane) override {
    if (acc_[lane]) copy_lane(state_, lane, Access::state(*acc_[lane]), 0);
    acc_[lane] = nullptr;
  }

 private:
  flight::Simd simd_;
  Setup<B> setup_;
  State<B> state_;
  MetricsAccumulator* acc_[B] = {};
};

}  // namespace

std::unique_ptr<flight::LaneObservers> observe(std::span<flight::Observer* const> lanes) {
  switch (lanes.size()) {
    case 1:
      return std::make_unique<Lanes<1>>(lanes);
    case 2:
      return std::make_unique<Lanes<2>>(lanes);
    case 4:
      return std::make_unique<Lanes<4>>(lanes);
    case 8:
      return std::make_unique<Lanes<8>>(lanes);
    default:
      return nullptr;
  }
}

}  // namespace quadmc::runner::metric_lanes
