#include "quadmc/random/sobol.hpp"

#include "quadmc/random/stream.hpp"

#include <bit>
#include <stdexcept>
#include <string>

namespace quadmc::random {

namespace {

// One line of new-joe-kuo-6.21201: degree s, coefficient a, initial m_1..m_s (dimensions 2..32).
struct JoeKuo {
  unsigned s;
  std::uint32_t a;
  std::array<std::uint32_t, 7> m;
};
constexpr JoeKuo kTable[] = {
    {1, 0, {1}},                         // d = 2
    {2, 1, {1, 3}},                      // 3
    {3, 1, {1, 3, 1}},                   // 4
    {3, 2, {1, 1, 1}},                   // 5
    {4, 1, {1, 1, 3, 3}},                // 6
    {4, 4, {1, 3, 5, 13}},               // 7
    {5, 2, {1, 1, 5, 5, 17}},            // 8
    {5, 4, {1, 1, 5, 5, 5}},             // 9
    {5, 7, {1, 1, 7, 11, 19}},           // 10
    {5, 11, {1, 1, 5, 1, 1}},            // 11
    {5, 13, {1, 1, 1, 3, 11}},           // 12
    {5, 14, {1, 3, 5, 5, 31}},           // 13
    {6, 1, {1, 3, 3, 9, 7, 49}},         // 14
    {6, 13, {1, 1, 1, 15, 21, 21}},      // 15
    {6, 16, {1, 3, 1, 13, 27, 49}},      // 16
    {6, 19, {1, 1, 1, 15, 7, 5}},        // 17
    {6, 22, {1, 3, 1, 15, 13, 25}},      // 18
    {6, 25, {1, 1, 5, 5, 19, 61}},       // 19
    {7, 1, {1, 3, 7, 11, 23, 15, 103}},  // 20
    {7, 4, {1, 3, 7, 13, 13, 15, 69}},   // 21
    {7, 7, {1, 1, 3, 13, 7, 35, 63}},    // 22
    {7, 8, {1, 3, 5, 9, 1, 25, 53}},     // 23
    {7, 14, {1, 3, 1, 13, 9, 35, 107}},  // 24
    {7, 19, {1, 3, 1, 5, 27, 61, 31}},   // 25
    {7, 21, {1, 1, 5, 11, 19, 41, 61}},  // 26
    {7, 28, {1, 3, 5, 3, 3, 13, 69}},    // 27
    {7, 31, {1, 1, 7, 13, 1, 19, 1}},    // 28
    {7, 32, {1, 3, 7, 5, 13, 19, 59}},   // 29
    {7, 37, {1, 1, 3, 9, 25, 29, 41}},   // 30
    {7, 41, {1, 3, 5, 13, 23, 1, 55}},   // 31
    {7, 42, {1, 3, 7, 3, 13, 59, 17}},   // 32
};
static_assert(std::size(kTable) + 1 == Sobol::kMaxDimensions);

}  // namespace

Sobol::Sobol(unsigned dimensions) : dims_(dimensions) {
  if (dimensions == 0 || dimensions > kMaxDimensions)
    throw std::invalid_argument("Sobol: " + std::to_string(dimensions) +
                                " dimensions requested, supported 1.." +
                                std::to_string(kMaxDimensions));
  // Dimension 1 is the van der Corput sequence: all m_k = 1.
  for (unsigned k = 0; k < kBits; ++k) v_[0][k] = std::uint32_t{1} << (kBits - 1 - k);
  for (unsigned j = 1; j < dims_; ++j) {
    const JoeKuo& e = kTable[j - 1];
    auto& v = v_[j];
    for (unsigned k = 0; k < e.s; ++k) v[k] = e.m[k] << (kBits - 1 - k);
    // Recurrence of the primitive polynomial x^s + a_1 x^(s-1) + ... + a_(s-1) x + 1.
    for (unsigned k = e.s; k < kBits; ++k) {
      std::uint32_t x = v[k - e.s] ^ (v[k - e.s] >> e.s);
      for (unsigned i = 1; i < e.s; ++i)
        if ((e.a >> (e.s - 1 - i)) & 1u) x ^= v[k - i];
      v[k] = x;
    }
  }
}

Sobol::Sobol(unsigned dimensions, std::uint64_t scramble_seed) : Sobol(dimensions) {
  scrambled_ = true;
  for (unsigned j = 0; j < dims_; ++j) {
    Stream s(scramble_seed, j, Purpose::sobol_scramble);
    // Row r of L (output digit r, digit 0 = bit 31) has a 1 on the diagonal and random bits
    // for the more significant input digits.
    std::array<std::uint32_t, kBits> row{};
    for (unsigned r = 0; r < kBits; ++r) {
      const std::uint32_t diag = std::uint32_t{1} << (kBits - 1 - r);
      const std::uint32_t above = r == 0 ? 0u : ~((diag << 1) - 1u);
      row[r] = diag | (static_cast<std::uint32_t>(s.next_u64() >> 32) & above);
    }
    for (auto& v : v_[j]) {
      std::uint32_t out = 0;
      for (unsigned r = 0; r < kBits; ++r)
        if (std::popcount(row[r] & v) & 1) out |= std::uint32_t{1} << (kBits - 1 - r);
      v = out;
    }
    shift_[j] = static_cast<std::uint32_t>(s.next_u64() >> 32);
  }
}

double Sobol::coordinate(std::uint64_t i, unsigned j) const noexcept {
  std::uint64_t g = i ^ (i >> 1);  // Gray code: consecutive points differ in one direction number
  std::uint32_t x = 0;
  for (unsigned k = 0; g != 0 && k < kBits; ++k, g >>= 1)
    if (g & 1u) x ^= v_[j][k];
  if (scrambled_) return (static_cast<double>(x ^ shift_[j]) + 0.5) * 0x1.0p-32;
  return static_cast<double>(x) * 0x1.0p-32;
}

void Sobol::point(std::uint64_t i, std::span<double> out) const noexcept {
  for (unsigned j = 0; j < dims_ && j < out.size(); ++j) out[j] = coordinate(i, j);
}

}  // namespace quadmc::random
