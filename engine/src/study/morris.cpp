// The Morris design's trajectories and their optimisation (morris.hpp).
#include "quadmc/study/morris.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "draw.hpp"

namespace quadmc::study {

unsigned morris_step(unsigned levels) noexcept {
  return levels / 2;
}

std::vector<std::uint32_t> morris_trajectory(std::uint64_t seed, std::size_t k, unsigned levels,
                                             std::uint64_t t) {
  if (levels < 2) throw std::invalid_argument("morris: at least 2 levels");
  const unsigned s = morris_step(levels);
  random::Stream st(seed, t, random::Purpose::morris);
  std::vector<std::uint32_t> base(k), start(k);
  for (std::size_t j = 0; j < k; ++j) {
    base[j] = static_cast<std::uint32_t>(detail::below(st, levels - s));
    const bool up = (st.next_u64() >> 63) != 0;
    start[j] = up ? base[j] : base[j] + s;
  }
  std::vector<std::size_t> perm(k);
  std::iota(perm.begin(), perm.end(), std::size_t{0});
  for (std::size_t i = k; i > 1; --i) std::swap(perm[i - 1], perm[detail::below(st, i)]);
  std::vector<std::uint32_t> out((k + 1) * k);
  std::copy(start.begin(), start.end(), out.begin());
  for (std::size_t i = 0; i < k; ++i) {
    auto* next = out.data() + (i + 1) * k;
    std::copy_n(out.data() + i * k, k, next);
    const std::size_t j = perm[i];
    next[j] = next[j] == base[j] ? base[j] + s : base[j];
  }
  return out;
}

double morris_distance(std::span<const std::uint32_t> a, std::span<const std::uint32_t> b,
                       std::size_t k, unsigned levels) {
  double sum = 0;
  for (std::size_t i = 0; i <= k; ++i)
    for (std::size_t j = 0; j <= k; ++j) {
      std::uint64_t sq = 0;
      for (std::size_t z = 0; z < k; ++z) {
        const std::int64_t d = std::int64_t{a[i * k + z]} - std::int64_t{b[j * k + z]};
        sq += static_cast<std::uint64_t>(d * d);
      }
      sum += std::sqrt(static_cast<double>(sq));
    }
  return sum / static_cast<double>(levels - 1);
}

double morris_spread(const std::vector<std::vector<std::uint32_t>>& set, std::size_t k,
                     unsigned levels) {
  double sum = 0;
  for (std::size_t a = 0; a < set.size(); ++a)
    for (std::size_t b = a + 1; b < set.size(); ++b) {
      const double d = morris_distance(set[a], set[b], k, levels);
      sum += d * d;
    }
  return std::sqrt(sum);
}

std::vector<std::uint64_t> morris_selection(std::uint64_t seed, std::size_t k,
                                            const MorrisSpec& spec, std::uint64_t r) {
  std::vector<std::uint64_t> chosen;
  if (spec.pool <= r || r < 2) {
    chosen.resize(r);
    std::iota(chosen.begin(), chosen.end(), std::uint64_t{0});
    return chosen;
  }
  if (spec.pool > kMaxMorrisPool) throw std::invalid_argument("morris: pool above the maximum");
  const std::size_t m = spec.pool;
  std::vector<std::vector<std::uint32_t>> pool(m);
  for (std::size_t t = 0; t < m; ++t) pool[t] = morris_trajectory(seed, k, spec.levels, t);
  std::vector<double> d2(m * m, 0.0);  // squared distances
  std::size_t fa = 0, fb = 1;
  for (std::size_t a = 0; a < m; ++a)
    for (std::size_t b = a + 1; b < m; ++b) {
      const double d = morris_distance(pool[a], pool[b], k, spec.levels);
      d2[a * m + b] = d2[b * m + a] = d * d;
      if (d * d > d2[fa * m + fb]) fa = a, fb = b;
    }
  std::vector<bool> taken(m, false);
  std::vector<double> gain(m, 0.0);  // what adding a candidate adds to the squared spread
  auto take = [&](std::size_t c) {
    taken[c] = true;
    chosen.push_back(c);
    for (std::size_t x = 0; x < m; ++x) gain[x] += d2[x * m + c];
  };
  take(fa);
  take(fb);
  while (chosen.size() < r) {
    std::size_t best = m;
    for (std::size_t x = 0; x < m; ++x)
      if (!taken[x] && (best == m || gain[x] > gain[best])) best = x;
    take(best);
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

std::vector<std::uint32_t> morris_levels(std::uint64_t seed, std::size_t k, const MorrisSpec& spec,
                                         std::uint64_t r) {
  std::vector<std::uint32_t> out;
  out.reserve(r * (k + 1) * k);
  for (const auto t : morris_selection(seed, k, spec, r)) {
    const auto traj = morris_trajectory(seed, k, spec.levels, t);
    out.insert(out.end(), traj.begin(), traj.end());
  }
  return out;
}

}  // namespace quadmc::study
