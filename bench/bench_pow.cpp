// quadmc_bench_pow: model::pow (quadmc/model/pow.hpp) against glibc's std::pow in the same run,
// over the wind profile's arguments (y / y0 in [0.01, 12], p = 1/7): values per second at one
// lane and at the lane widths the lockstep kernels use (SSE2 x2 in 8 lanes, AVX2 x4, AVX-512 x8
// where the CPU has them), the median of --reps rounds, each round's ratio to std::pow timed
// beside it. A benchmark, not a test: docs/performance.md quotes it.
//   quadmc_bench_pow [--reps N]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "median.hpp"
#include "quadmc/model/pow.hpp"

namespace {

using Clock = std::chrono::steady_clock;
constexpr int kValues = 1 << 14;
constexpr int kPasses = 40;

struct Data {
  std::vector<double> x, p, r;
};

// The kernels' instruction sets, inlined into functions built for them (as kernel_*.cpp are).
[[gnu::target("avx2")]] void lanes_avx2(Data& d) {
  for (int i = 0; i < kValues; i += 4) quadmc::model::pow_lanes<4>(&d.x[i], &d.p[i], &d.r[i]);
}
[[gnu::target("avx512f")]] void lanes_avx512(Data& d) {
  for (int i = 0; i < kValues; i += 8) quadmc::model::pow_lanes<8>(&d.x[i], &d.p[i], &d.r[i]);
}

template <class F>
double values_per_second(Data& d, F&& f) {
  const auto t0 = Clock::now();
  for (int k = 0; k < kPasses; ++k) {
    f(d);
    asm volatile("" ::: "memory");  // every pass computes
  }
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  return kValues * static_cast<double>(kPasses) / s;
}

using quadmc::bench::median;

}  // namespace

int main(int argc, char** argv) {
  int reps = 7;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--reps") == 0 && i + 1 < argc) {
      reps = std::max(1, std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr, "usage: quadmc_bench_pow [--reps N]\n");
      return 2;
    }
  }
  Data d{std::vector<double>(kValues), std::vector<double>(kValues, 1.0 / 7.0),
         std::vector<double>(kValues)};
  std::mt19937_64 g(11);
  std::uniform_real_distribution<double> u(0.01, 12.0);
  for (double& v : d.x) v = u(g);

  struct Way {
    std::string name;
    void (*f)(Data&);
  };
  std::vector<Way> ways{{"model::pow, 1 lane",
                         [](Data& e) {
                           for (int i = 0; i < kValues; ++i)
                             e.r[i] = quadmc::model::pow(e.x[i], e.p[i]);
                         }},
                        {"model::pow, 8 lanes (SSE2)", [](Data& e) {
                           for (int i = 0; i < kValues; i += 8)
                             quadmc::model::pow_lanes<8>(&e.x[i], &e.p[i], &e.r[i]);
                         }}};
  if (__builtin_cpu_supports("avx2")) ways.push_back({"model::pow, 4 lanes (AVX2)", lanes_avx2});
  if (__builtin_cpu_supports("avx512f"))
    ways.push_back({"model::pow, 8 lanes (AVX-512)", lanes_avx512});
  const auto glibc = [](Data& e) {
    for (int i = 0; i < kValues; ++i) e.r[i] = std::pow(e.x[i], e.p[i]);
  };

  std::vector<double> base;
  std::vector<std::vector<double>> rate(ways.size()), ratio(ways.size());
  for (int r = 0; r < reps; ++r) {
    const double b = values_per_second(d, glibc);
    base.push_back(b);
    for (std::size_t w = 0; w < ways.size(); ++w) {
      rate[w].push_back(values_per_second(d, ways[w].f));
      ratio[w].push_back(rate[w].back() / b);
    }
  }
  std::printf("std::pow (glibc), 1 thread:        %12.0f values/s (median of %d)\n", median(base),
              reps);
  for (std::size_t w = 0; w < ways.size(); ++w)
    std::printf("%-34s %12.0f values/s  ratio to std::pow %.2f (median)\n", ways[w].name.c_str(),
                median(rate[w]), median(ratio[w]));
  return 0;
}
