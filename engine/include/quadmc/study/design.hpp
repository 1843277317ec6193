#pragma once
// Sampling designs: how the random parameters' unit-cube points are chosen. A design row is a
// point u in (0,1)^k (k = number of random parameters), turned into values by each parameter's
// inverse CDF. Every row is a pure function of (seed, design size, row).

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "quadmc/study/morris.hpp"

namespace quadmc::study {

enum class DesignKind { random, lhs, sobol, saltelli, morris };
inline constexpr const char* kDesignNames[] = {"random", "lhs", "sobol", "saltelli", "morris"};

struct SamplingSpec {
  DesignKind design = DesignKind::random;
  std::uint64_t samples = 1;  // random/lhs/sobol: rows; saltelli: N base samples; morris: r
  bool allow_large = false;   // permit more runs than the study limit
  bool scramble = false;      // sobol/saltelli: scrambled Sobol points keyed by the seed
  MorrisSpec morris;          // morris: levels p and the optimisation's pool
};

// The rows of a design for k random parameters.
//   random:   row r of grid point g is drawn in sample_values() from Stream(seed, sample,
//             Purpose::parameters), one uniform_open() per random parameter in listed order.
//   lhs:      u[r][j] = (perm_j[r] + U[r][j]) / n: perm_j a Fisher-Yates permutation of 0..n-1
//             from Stream(seed, j, lhs_permutation), U[r][j] from Stream(seed, r, lhs_jitter):
//             each of the n strata of every dimension holds exactly one row.
//   sobol:    row r is Sobol point r + 1 (the origin is skipped), Joe-Kuo directions; scrambled
//             (random::Sobol's matrix scrambling + digital shift, keyed by the seed) if asked, and
//             then row r is point r: a scrambled point 0 is not the origin, and dropping it would
//             break the balance of every block of 2^m rows (Owen 2021, "On dropping the first
//             Sobol' point").
//   saltelli: N base samples, rows = N (k + 2); row i (k + 2) + m is, for base sample i,
//             m = 0: A_i; m = 1..k: AB^(m)_i (A_i with column m-1 taken from B_i); m = k + 1: B_i.
//             A_i and B_i are the first and last k coordinates of the 2k-dimensional Sobol point
//             i + 1 (point i when scrambled; Saltelli 2010; the SALib order without second-order
//             rows).
//   morris:   r trajectories, rows = r (k + 1); row t (k + 1) + i is point i of trajectory t
//             (morris.hpp), coordinate j at the centre of its level's stratum, (l + 1/2) / p.
class Design {
 public:
  Design(DesignKind kind, std::uint64_t samples, std::size_t dimensions, std::uint64_t seed,
         bool scramble = false, const MorrisSpec& morris = {});

  DesignKind kind() const noexcept { return kind_; }
  std::size_t dimensions() const noexcept { return dims_; }
  std::uint64_t rows() const noexcept;
  // Unit-cube point of row r for the structured designs (lhs, sobol, saltelli, morris). For
  // `random` the point depends on the global sample index: use random_point().
  void point(std::uint64_t row, std::span<double> u) const;
  // The `random` design's point for global sample k.
  void random_point(std::uint64_t sample, std::span<double> u) const;
  // Largest number of random parameters a design supports (Sobol dimension limit).
  static std::size_t max_dimensions(DesignKind kind) noexcept;

 private:
  DesignKind kind_;
  std::uint64_t samples_;
  std::size_t dims_;
  std::uint64_t seed_;
  std::uint64_t first_point_;  // Sobol index of row 0: 1 (skip the origin), 0 when scrambled
  unsigned levels_;            // morris: p
  std::shared_ptr<const void> state_;  // lhs permutations, Sobol directions or Morris levels
};

}  // namespace quadmc::study
