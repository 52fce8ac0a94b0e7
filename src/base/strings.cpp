#include "scrim/base/strings.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "scrim/base/error.hpp"

namespace scrim {

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

std::string to_lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool starts_with_icase(std::string_view s, std::string_view prefix) {
  return s.size() >= prefix.size() && to_lower(s.substr(0, prefix.size())) == to_lower(prefix);
}

std::vector<std::string> split(std::string_view s, std::string_view separators) {
  std::vector<std::string> pieces;
  std::size_t start = 0;
  while (start <= s.size()) {
    std::size_t end = s.find_first_of(separators, start);
    if (end == std::string_view::npos) end = s.size();
    if (end > start) pieces.emplace_back(s.substr(start, end - start));
    start = end + 1;
  }
  return pieces;
}

double parse_double(std::string_view text, std::string_view what) {
  std::string t(trim(text));
  if (t.empty()) throw Error(cat(what, ": expected a number, got nothing"));
  char* end = nullptr;
  double v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size()) throw Error(cat(what, ": '", t, "' is not a number"));
  return v;
}

long long parse_integer(std::string_view text, std::string_view what) {
  std::string_view t = trim(text);
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  long long v = 0;
  auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec == std::errc::result_out_of_range && ptr == t.data() + t.size())
    throw Error(cat(what, ": '", trim(text), "' is too large (a whole number from -9223372036854775808 to ",
                    "9223372036854775807)"));
  if (t.empty() || ec != std::errc() || ptr != t.data() + t.size())
    throw Error(cat(what, ": '", trim(text), "' is not an integer"));
  return v;
}

std::string precise(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.10g", v);
  return text;
}

std::vector<double> parse_doubles(std::string_view text, std::size_t count, std::string_view what) {
  std::vector<double> values;
  for (const std::string& piece : split(text, ", \t")) values.push_back(parse_double(piece, what));
  if (count != 0 && values.size() != count)
    throw Error(cat(what, ": expected ", count, " comma-separated numbers, got '", text, "'"));
  return values;
}

}  // namespace scrim
