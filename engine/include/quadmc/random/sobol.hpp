#pragma once
// Sobol low-discrepancy sequence in base 2 with the Joe-Kuo direction numbers
// (new-joe-kuo-6.21201, S. Joe and F. Y. Kuo, SIAM J. Sci. Comput. 30, 2635-2654, 2008),
// 32-bit. Point i is computed directly from the Gray code of i, so any point is a pure function
// of its index (no state, any order, any thread).
// Optional scrambling (Matousek's linear matrix scrambling + a digital shift, keyed by a seed):
// each dimension's direction numbers are multiplied by a random lower-triangular binary matrix
// with unit diagonal and the result XORed with a random shift; this keeps every (t,m,s)-net
// property, and a scrambled point is reported at the centre of its 2^-32 cell, inside (0, 1).

#include <array>
#include <cstdint>
#include <span>

namespace quadmc::random {

class Sobol {
 public:
  static constexpr unsigned kMaxDimensions = 32;
  static constexpr unsigned kBits = 32;  // points i < 2^32

  // Throws std::invalid_argument when dimensions is 0 or above kMaxDimensions.
  explicit Sobol(unsigned dimensions);
  // Scrambled by matrices and shifts drawn from Stream(seed, dimension, Purpose::sobol_scramble).
  Sobol(unsigned dimensions, std::uint64_t scramble_seed);

  unsigned dimensions() const noexcept { return dims_; }
  // Coordinate j (0-based) of point i; point 0 is the origin, point 1 is (0.5, ..., 0.5).
  double coordinate(std::uint64_t i, unsigned j) const noexcept;
  // All coordinates of point i; out.size() must equal dimensions().
  void point(std::uint64_t i, std::span<double> out) const noexcept;

 private:
  unsigned dims_;
  bool scrambled_ = false;
  std::array<std::array<std::uint32_t, kBits>, kMaxDimensions> v_{};  // direction numbers
  std::array<std::uint32_t, kMaxDimensions> shift_{};                 // digital shift
};

}  // namespace quadmc::random
