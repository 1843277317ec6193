#pragma once
// Private to engine/src/study: the study file reader's pieces (one file per section), sharing the
// issue collector and its pointer conventions.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "quadmc/study/study.hpp"

namespace quadmc::study::detail {

using nlohmann::json;

// Issue collector with the study file's pointer conventions.
struct Ctx {
  std::vector<Issue>& issues;
  void add(const std::string& p, std::string m) { issues.push_back({p, std::move(m)}); }
  void expected(const std::string& p, const json& j, const std::string& what) {
    add(p, "found " + config::brief(j) + ", expected " + what);
  }
  // Unknown keys of an object, with the closest valid key.
  void keys(const json& j, const std::string& p, const std::vector<std::string>& valid) {
    for (const auto& [key, value] : j.items())
      if (std::find(valid.begin(), valid.end(), key) == valid.end())
        add(p + "/" + config::escape_pointer_token(key),
            "unknown key \"" + key + "\" (did you mean \"" + config::closest_key(key, valid) +
                "\"?)");
  }
  bool number(const json& j, const std::string& p, double& out) {
    if (!j.is_number()) {
      expected(p, j, "a number");
      return false;
    }
    out = j.get<double>();
    return true;
  }
};

// a * b, or nothing when it does not fit in 64 bits (counts derived from the input are checked).
std::optional<std::uint64_t> checked_mul(std::uint64_t a, std::uint64_t b);

// Longest parameter or variant name, in bytes: the results file stores variant names in 64-byte
// fields (NUL-terminated) and uses both as HDF5 link names.
inline constexpr std::size_t kMaxNameBytes = 63;
// Why `name` cannot name a parameter or variant (HDF5 link names: no '/', not "." or "..", no
// control characters, at most kMaxNameBytes), or empty if it can.
std::string name_problem(const std::string& name);

// One entry of /parameters (at pointer p); appended to `out` only if it read cleanly.
void read_parameter(Ctx& c, const json& j, const std::string& p, const json& base_json,
                    std::vector<ParameterSpec>& out);
// The extreme values a parameter can take, each with the study-file pointer that gives it.
std::vector<std::pair<json, std::string>> extremes(const ParameterSpec& s, const std::string& p);
// The values a parameter practically reaches: every grid/choice value, or the 1e-9 and 1 - 1e-9
// quantiles of a distribution (flyability is judged there, physical validity at extremes()).
std::vector<std::pair<json, std::string>> practical_extremes(const ParameterSpec& s,
                                                             const std::string& p);
// True when one pointer addresses a part of the other's value (or the same value).
bool overlaps(const std::string& a, const std::string& b);

// /sampling into `out` (defaults kept where absent or wrong).
void read_sampling(Ctx& c, const json& j, SamplingSpec& out);
// /outputs into `out`; trajectory samples are checked against `sample_count` when known.
void read_outputs(Ctx& c, const json& j, OutputsSpec& out,
                  std::optional<std::uint64_t> sample_count);

}  // namespace quadmc::study::detail
