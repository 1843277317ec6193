#include "quadmc/runner/shard.hpp"

#include <charconv>
#include <stdexcept>

namespace quadmc::runner {

Shard parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  Shard s;
  auto parse = [&](std::string_view part, std::uint64_t& out) {
    const auto* end = part.data() + part.size();
    const auto [p, ec] = std::from_chars(part.data(), end, out);
    return ec == std::errc() && p == end && !part.empty();
  };
  if (slash == std::string::npos || !parse(std::string_view(text).substr(0, slash), s.index) ||
      !parse(std::string_view(text).substr(slash + 1), s.count))
    throw std::invalid_argument("shard '" + text + "' is not K/N (e.g. 0/4)");
  if (s.count == 0 || s.index >= s.count)
    throw std::invalid_argument("shard '" + text + "' needs 0 <= K < N");
  return s;
}

std::vector<std::uint64_t> shard_samples(const Shard& shard, std::uint64_t sample_count) {
  std::vector<std::uint64_t> v;
  for (std::uint64_t k = shard.index; k < sample_count; k += shard.count) v.push_back(k);
  return v;
}

}  // namespace quadmc::runner
