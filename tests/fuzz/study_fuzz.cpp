// libFuzzer target for the study parser and validator: any bytes are
// read as a study file. The only acceptable outcomes are a Study or a ValidationError (which
// names the JSON pointer); any other exception, a crash, a hang or a sanitizer report is a bug.
// A study that parses is also expanded: the sample count, and the patched configuration of its
// first and last sample (the validator's promise is that every sample of a valid study is
// flyable or refused with a ValidationError).
// Build and run: scripts/fuzz (docs/testing.md).
#include <cstddef>
#include <cstdint>
#include <string>

#include "quadmc/study/study.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace quadmc;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const nlohmann::json j = study::parse_json_text(text);
    const study::Study s = study::parse_study(j);
    const std::uint64_t n = s.sample_count();
    if (n > 0) {
      (void)study::config_for_sample(s, 0);
      (void)study::config_for_sample(s, n - 1);
    }
    (void)s.canonical.dump();
  } catch (const study::ValidationError& e) {
    // Every issue carries a message; an empty what() would be a useless error.
    if (std::string(e.what()).empty()) __builtin_trap();
  }
  return 0;
}
