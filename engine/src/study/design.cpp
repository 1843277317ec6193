#include "quadmc/study/design.hpp"

#include <cmath>
#include <numeric>
#include <stdexcept>

#include "quadmc/random/sobol.hpp"
#include "quadmc/random/stream.hpp"

#include "draw.hpp"

namespace quadmc::study {

namespace {

struct LhsState {
  std::vector<std::vector<std::uint64_t>> perm;  // perm[j][r]: stratum of row r in dimension j
};

std::shared_ptr<const random::Sobol> make_sobol(unsigned dims, std::uint64_t seed, bool scramble) {
  return scramble ? std::make_shared<const random::Sobol>(dims, seed)
                  : std::make_shared<const random::Sobol>(dims);
}

}  // namespace

Design::Design(DesignKind kind, std::uint64_t samples, std::size_t dimensions, std::uint64_t seed,
               bool scramble, const MorrisSpec& morris)
    : kind_(kind),
      samples_(samples),
      dims_(dimensions),
      seed_(seed),
      first_point_(scramble ? 0 : 1),
      levels_(morris.levels) {
  if (dimensions > max_dimensions(kind))
    throw std::invalid_argument("design supports at most " + std::to_string(max_dimensions(kind)) +
                                " random parameters");
  switch (kind) {
    case DesignKind::random:
      break;
    case DesignKind::lhs: {
      auto st = std::make_shared<LhsState>();
      st->perm.resize(dims_);
      for (std::size_t j = 0; j < dims_; ++j) {
        auto& p = st->perm[j];
        p.resize(samples_);
        std::iota(p.begin(), p.end(), std::uint64_t{0});
        random::Stream s(seed_, j, random::Purpose::lhs_permutation);
        for (std::uint64_t i = samples_; i > 1; --i) std::swap(p[i - 1], p[detail::below(s, i)]);
      }
      state_ = st;
      break;
    }
    case DesignKind::sobol:
      if (dims_ > 0) state_ = make_sobol(static_cast<unsigned>(dims_), seed_, scramble);
      break;
    case DesignKind::saltelli:
      if (dims_ > 0) state_ = make_sobol(static_cast<unsigned>(2 * dims_), seed_, scramble);
      break;
    case DesignKind::morris:
      state_ = std::make_shared<const std::vector<std::uint32_t>>(
          morris_levels(seed_, dims_, morris, samples_));
      break;
  }
}

std::size_t Design::max_dimensions(DesignKind kind) noexcept {
  switch (kind) {
    case DesignKind::sobol:
      return random::Sobol::kMaxDimensions;
    case DesignKind::saltelli:
      return random::Sobol::kMaxDimensions / 2;
    default:
      return 1000;
  }
}

std::uint64_t Design::rows() const noexcept {
  switch (kind_) {
    case DesignKind::saltelli:
      return samples_ * (dims_ + 2);
    case DesignKind::morris:
      return samples_ * (dims_ + 1);
    default:
      return samples_;
  }
}

void Design::point(std::uint64_t row, std::span<double> u) const {
  if (u.size() != dims_) throw std::invalid_argument("Design::point: wrong dimension");
  if (row >= rows()) throw std::out_of_range("Design::point: row out of range");
  switch (kind_) {
    case DesignKind::random:
      throw std::logic_error("Design::point: the random design is drawn per sample");
    case DesignKind::lhs: {
      const auto& st = *static_cast<const LhsState*>(state_.get());
      random::Stream s(seed_, row, random::Purpose::lhs_jitter);
      const double n = static_cast<double>(samples_);
      for (std::size_t j = 0; j < dims_; ++j)
        // (n - 1 + u) / n can round up to 1: keep the point inside the open cube.
        u[j] = std::fmin((static_cast<double>(st.perm[j][row]) + s.uniform_open()) / n,
                         0x1.fffffffffffffp-1);
      break;
    }
    case DesignKind::sobol: {
      const auto& sob = *static_cast<const random::Sobol*>(state_.get());
      for (std::size_t j = 0; j < dims_; ++j)
        u[j] = sob.coordinate(row + first_point_, static_cast<unsigned>(j));
      break;
    }
    case DesignKind::saltelli: {
      const auto& sob = *static_cast<const random::Sobol*>(state_.get());
      const std::uint64_t i = row / (dims_ + 2), m = row % (dims_ + 2);
      for (std::size_t j = 0; j < dims_; ++j) {
        // Column j comes from B in the B row and in AB^(j+1), from A otherwise.
        const bool from_b = (m == dims_ + 1) || (m == j + 1);
        u[j] = sob.coordinate(i + first_point_, static_cast<unsigned>(from_b ? dims_ + j : j));
      }
      break;
    }
    case DesignKind::morris: {
      const auto& lv = *static_cast<const std::vector<std::uint32_t>*>(state_.get());
      for (std::size_t j = 0; j < dims_; ++j) u[j] = morris_unit(lv[row * dims_ + j], levels_);
      break;
    }
  }
}

void Design::random_point(std::uint64_t sample, std::span<double> u) const {
  random::Stream s(seed_, sample, random::Purpose::parameters);
  for (auto& x : u) x = s.uniform_open();
}

}  // namespace quadmc::study
