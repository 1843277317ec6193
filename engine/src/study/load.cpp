// Reading a study file: JSON text with line and column errors (study.hpp).
#include <fstream>
#include <sstream>

#include "quadmc/study/study.hpp"

namespace quadmc::study {

using nlohmann::json;

json parse_json_text(const std::string& text) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    // Line and column of the byte where parsing stopped (1-based).
    std::size_t line = 1, col = 1;
    const std::size_t end = std::min<std::size_t>(e.byte == 0 ? 0 : e.byte - 1, text.size());
    for (std::size_t i = 0; i < end; ++i) {
      if (text[i] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
    std::string what = e.what();
    if (auto pos = what.find("] "); pos != std::string::npos) what = what.substr(pos + 2);
    // nlohmann's own "parse error at line L, column C: " would repeat ours.
    if (auto pos = what.find(": ");
        what.rfind("parse error at line", 0) == 0 && pos != std::string::npos)
      what = what.substr(pos + 2);
    throw ValidationError({{"", "malformed JSON at line " + std::to_string(line) + ", column " +
                                    std::to_string(col) + ": " + what}});
  }
}

Study load_study(const std::filesystem::path& path, const ParseOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ValidationError({{"", "cannot read study file " + path.string()}});
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_study(parse_json_text(ss.str()), options);
}

}  // namespace quadmc::study
