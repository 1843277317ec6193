// Which lockstep kernel runs: the CPU's widest instruction set unless QUADMC_SIMD or
// set_simd_level says otherwise (docs/performance.md). Every level computes the same bits.
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "batch.hpp"
#include "quadmc/flight/lockstep.hpp"

namespace quadmc::flight {
namespace {

bool cpu_has(Simd s) {
  switch (s) {
    case Simd::scalar:
    case Simd::sse2:
      return true;
    case Simd::avx2:
      return __builtin_cpu_supports("avx2");
    case Simd::avx512:
      return __builtin_cpu_supports("avx512f");
  }
  return false;
}

}  // namespace

lockstep::Kernel lockstep::kernel_of(Simd s, int lanes) {
  switch (s) {
    case Simd::sse2:
      return model::lanes::sse2::kernel(lanes);
    case Simd::avx2:
      return model::lanes::avx2::kernel(lanes);
    case Simd::avx512:
      return model::lanes::avx512::kernel(lanes);
    case Simd::scalar:
      break;
  }
  return {};
}

namespace {

Simd default_level() {
  if (const char* e = std::getenv("QUADMC_SIMD"); e && *e) {
    const Simd s = parse_simd(e);
    if (!cpu_has(s))
      throw std::invalid_argument(std::string("QUADMC_SIMD=") + e + ": this CPU cannot run it");
    return s;
  }
  if (cpu_has(Simd::avx512)) return Simd::avx512;
  if (cpu_has(Simd::avx2)) return Simd::avx2;
  return Simd::sse2;
}

}  // namespace

bool simd_supported(Simd s) {
  return cpu_has(s);
}

Simd parse_simd(const std::string& name) {
  for (int i = 0; i < 4; ++i)
    if (name == kSimdNames[i]) return static_cast<Simd>(i);
  throw std::invalid_argument("unknown SIMD level '" + name +
                              "' (known: scalar, sse2, avx2, avx512)");
}

const char* simd_name(Simd s) {
  return kSimdNames[static_cast<int>(s)];
}

Simd simd_level() {
  static const Simd level = default_level();
  return level;
}

Simd choose_simd(const std::string& name) {
  if (name.empty()) return simd_level();
  const Simd s = parse_simd(name);
  if (!cpu_has(s))
    throw std::invalid_argument(std::string("SIMD level ") + name + ": this CPU cannot run it");
  return s;
}

int simd_lanes(Simd s) {
  switch (s) {
    case Simd::scalar:
      return 1;
    case Simd::sse2:
      return 2;
    case Simd::avx2:
      return 4;
    case Simd::avx512:
      return 8;
  }
  return 1;
}

}  // namespace quadmc::flight
