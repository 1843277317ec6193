#pragma once
// The median the benchmarks quote (these machines are noisy: a mean would follow the outliers).

#include <algorithm>
#include <vector>

namespace quadmc::bench {

inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace quadmc::bench
