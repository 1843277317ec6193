#pragma once
// The model variants each sample is flown in (factor toggles, MODEL.md section 3).

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "quadmc/config/json.hpp"

namespace quadmc::study {

struct Variant {
  std::string name;
  Factors factors;
};

// Name of a factor set: enabled toggles in kFactorNames order joined by "+", e.g. "gyro+drag";
// all off is "simplified".
std::string variant_name(const Factors& f);

// The variants of a study's `factors` section, with the reference's index. Forms:
//   {"full_factorial": [t...]}  2^n variants; variant v has toggle i on iff bit i of v is set
//                              (first listed toggle = lowest bit), so v = 0 is all off;
//   {"one_at_a_time": [t...]}   all off, then each toggle alone, in the listed order;
//   {"variants": {name: {toggle: bool, ...}, ...}}  explicit, ordered by name (JSON objects are
//                              unordered); unlisted toggles are off.
//   "baseline": {toggle: bool, ...}  with full_factorial or one_at_a_time: toggles kept on in
//                              every variant (e.g. wind on while gyro and drag are toggled one at a
//                              time); the listed toggles must be off in it.
// "reference" names the reference variant; default: the variant with every factor off (with a
// baseline: the baseline itself).
// Issues are appended with pointers under `prefix` (e.g. "/factors").
struct VariantSet {
  std::vector<Variant> variants;
  std::size_t reference = 0;
};
VariantSet read_variants(const nlohmann::json& j, std::vector<config::Issue>& issues,
                         const std::string& prefix);

}  // namespace quadmc::study
