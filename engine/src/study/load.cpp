// Reading a study file: JSON text with line and column errors (study.hpp).
#include <cctype>
#include <fstream>
#include <sstream>
#include <system_error>

#include "quadmc/study/study.hpp"

namespace quadmc::study {

using nlohmann::json;

namespace {

// Line and column (1-based) of byte `end` of the text.
std::string where(const std::string& text, std::size_t end) {
  std::size_t line = 1, col = 1;
  end = std::min(end, text.size());
  for (std::size_t i = 0; i < end; ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(col);
}

// Offset of the first number literal `token` in the text (not inside a longer literal), or npos.
std::size_t find_number(const std::string& text, const std::string& token) {
  const auto part_of_number = [](char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) || ch == '.' || ch == '-' || ch == '+';
  };
  for (std::size_t pos = text.find(token); pos != std::string::npos;
       pos = text.find(token, pos + 1)) {
    const std::size_t after = pos + token.size();
    if ((pos == 0 || !part_of_number(text[pos - 1])) &&
        (after >= text.size() || !part_of_number(text[after])))
      return pos;
  }
  return std::string::npos;
}

}  // namespace

json parse_json_text(const std::string& text) {
  try {
    return json::parse(text);
  } catch (const json::out_of_range& e) {
    // A number too large for a double (e.g. 1e400): nlohmann names the literal, not its place.
    std::string what = e.what();
    const auto q = what.find('\''), r = what.rfind('\'');
    std::string at;
    if (q != std::string::npos && r > q) {
      const auto pos = find_number(text, what.substr(q + 1, r - q - 1));
      if (pos != std::string::npos) at = " at " + where(text, pos);
    }
    throw ValidationError(
        {{"", "malformed JSON" + at + ": number " +
                  (q != std::string::npos && r > q ? what.substr(q + 1, r - q - 1) : "") +
                  " is outside the range of a double (about 1.8e308); expected a finite number"}});
  } catch (const json::parse_error& e) {
    // Line and column of the byte where parsing stopped.
    const std::string at = where(text, e.byte == 0 ? 0 : e.byte - 1);
    std::string what = e.what();
    if (auto pos = what.find("] "); pos != std::string::npos) what = what.substr(pos + 2);
    // nlohmann's own "parse error at line L, column C: " would repeat ours.
    if (auto pos = what.find(": ");
        what.rfind("parse error at line", 0) == 0 && pos != std::string::npos)
      what = what.substr(pos + 2);
    throw ValidationError({{"", "malformed JSON at " + at + ": " + what}});
  }
}

Study load_study(const std::filesystem::path& path, const ParseOptions& options) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw ValidationError(std::vector<Issue>{
        {"", "is a directory, expected a study file (JSON), e.g. studies/smoke.json"}});
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw ValidationError(std::vector<Issue>{
        {"", "cannot be read (missing, or no permission), expected a readable study file"}});
  std::stringstream ss;
  ss << in.rdbuf();
  json j = parse_json_text(ss.str());
  // Explicit variants keep the order they are written in (their variant ids): a json object
  // sorts its keys, so the order is read from the text and written to /factors/order.
  if (j.is_object() && j.contains("factors") && j["factors"].is_object() &&
      j["factors"].contains("variants") && j["factors"]["variants"].is_object() &&
      !j["factors"].contains("order")) {
    const auto written = nlohmann::ordered_json::parse(ss.str());  // alive while iterated
    json order = json::array();
    for (const auto& [name, value] : written["factors"]["variants"].items()) order.push_back(name);
    j["factors"]["order"] = std::move(order);
  }
  return parse_study(j, options);
}

}  // namespace quadmc::study
