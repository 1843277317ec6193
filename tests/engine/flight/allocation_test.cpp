// No allocation inside the time loop: the number of heap allocations of a flight does not depend
// on how many steps it takes. (Global operator new is replaced for this test executable only to
// count; it forwards to malloc.)
#include <cstdlib>
#include <new>
#include <string>

#include <gtest/gtest.h>

#include "quadmc/flight/flight.hpp"

// The replaced operator new/delete below forward to malloc/free by design; GCC 12 at -O2 with
// sanitizers inlines them into the test and flags the pairing as mismatched (a false positive).
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace {
long g_allocations = 0;
bool g_counting = false;
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting) ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

namespace quadmc::flight {
namespace {

class CountSteps : public Observer {
 public:
  void on_step(const StepSample& s) override { last_t = s.t; }
  double last_t = 0.0;
};

long allocations_of_flight(double duration, bool turbulent) {
  FlightConfig cfg;
  cfg.scenario.duration = duration;
  cfg.wind.turbulence.enabled = turbulent;
  Factors f;
  f.centripetal = f.gyro = f.drag = f.wind = true;
  random::Stream rng(1, 2, random::Purpose::turbulence);
  CountSteps obs;
  Observer* list[] = {&obs};
  g_allocations = 0;
  g_counting = true;
  const Outcome o = fly(cfg, f, &rng, list);
  g_counting = false;
  EXPECT_EQ(o.status, Status::ok) << o.message;
  EXPECT_EQ(obs.last_t, duration);
  return g_allocations;
}

TEST(Allocation, NoneInsideTheTimeLoop) {
  // The counter sees allocations at all.
  g_allocations = 0;
  g_counting = true;
  auto* probe = new std::string(100, 'x');
  g_counting = false;
  EXPECT_EQ(probe->size(), 100u);
  delete probe;
  EXPECT_GE(g_allocations, 1);

  for (bool turbulent : {false, true}) {
    const long short_flight = allocations_of_flight(1.0, turbulent);
    const long long_flight = allocations_of_flight(7.0, turbulent);  // 6000 more steps
    EXPECT_EQ(short_flight, long_flight) << "turbulence " << turbulent;
  }
}

}  // namespace
}  // namespace quadmc::flight
