#pragma once
// The Morris screening design (Morris 1991, "Factorial sampling plans for preliminary computational
// experiments"): r trajectories of k + 1 points on a grid of p levels per parameter, each point
// one step of delta from the previous one in exactly one parameter, so that the difference of a
// metric between consecutive points is one elementary effect of that parameter.
//
// Grid coordinates are x = l / (p - 1), l = 0..p-1. A step moves s = floor(p / 2) levels, so
// delta = s / (p - 1) = p / (2 (p - 1)) for even p (Morris's choice, which gives every level the
// same probability; odd p keeps the step on the grid, at delta = (p - 1) / (2 (p - 1)) = 1/2).
//
// Candidate trajectory t (Campolongo, Cariboni & Saltelli 2007's form of Morris's B*) is drawn
// from Stream(seed, t, Purpose::morris): per parameter j in order, a base level b_j uniform on
// 0..p-1-s and a direction bit (up: the trajectory starts at b_j, down: at b_j + s), then a
// Fisher-Yates permutation of 0..k-1; point i + 1 is point i with parameter perm[i] moved to its
// other level. Trajectories are independent of r and of each other: candidate t is the same in
// every design of this seed, k and p.
//
// Optimisation (Campolongo et al. 2007): out of a pool of M candidates keep the r that spread
// furthest over the cube. The distance of two trajectories is the sum, over every pair of their
// points, of the Euclidean distance in grid coordinates; the spread of a set is the square root
// of the sum of its pairs' squared distances. The best r-subset of M is a combinatorial search
// (C(M, r) sets); the design builds it greedily instead (as Ruano et al. 2012 proposed): the
// farthest pair first, then each time the candidate that increases the spread most (lowest index
// on ties). Cost: M^2 / 2 distances of (k + 1)^2 point pairs each.

#include <cstdint>
#include <span>
#include <vector>

namespace quadmc::study {

struct MorrisSpec {
  unsigned levels = 4;     // p >= 2
  std::uint64_t pool = 0;  // M candidates for the optimisation, M >= r; 0: no optimisation
};

inline constexpr std::uint64_t kMaxMorrisPool = 1000;  // the distance matrix is M x M

// Levels a step moves: floor(p / 2).
unsigned morris_step(unsigned levels) noexcept;
// Level indices of candidate trajectory t: (k + 1) rows of k levels in 0..p-1, row-major.
std::vector<std::uint32_t> morris_trajectory(std::uint64_t seed, std::size_t k, unsigned levels,
                                             std::uint64_t t);
// Campolongo's distance between two trajectories of k parameters (grid coordinates).
double morris_distance(std::span<const std::uint32_t> a, std::span<const std::uint32_t> b,
                       std::size_t k, unsigned levels);
// The spread of a set of trajectories: sqrt(sum over pairs of distance^2).
double morris_spread(const std::vector<std::vector<std::uint32_t>>& set, std::size_t k,
                     unsigned levels);
// The candidates a design of r trajectories uses, ascending: 0..r-1 without a pool (or with
// M = r), the greedy choice out of 0..M-1 otherwise.
std::vector<std::uint64_t> morris_selection(std::uint64_t seed, std::size_t k,
                                            const MorrisSpec& spec, std::uint64_t r);
// The design's level rows: r (k + 1) rows of k levels; trajectory i is candidate selection[i].
std::vector<std::uint32_t> morris_levels(std::uint64_t seed, std::size_t k, const MorrisSpec& spec,
                                         std::uint64_t r);
// The unit-cube coordinate of level l: the centre of the l-th of p equal-probability strata,
// (l + 1/2) / p. Every level is then a finite value of any distribution (a normal parameter has
// no 0 and 1 quantiles), and a step of s levels moves u by s / p (1/2 for even p).
inline double morris_unit(std::uint32_t level, unsigned levels) noexcept {
  return (static_cast<double>(level) + 0.5) / static_cast<double>(levels);
}

}  // namespace quadmc::study
