// Series of files by name: run_%04d.nrrd (printf: %d, %0Nd) or out/*.vti (glob: *, ?), in the
// last component of the path only. Steps sort by their number — the one %d matched, or for a
// glob the last run of digits in the name — then by name, so run_10 follows run_9.
#include <algorithm>
#include <cstdio>
#include <regex>

#include "file_series.hpp"
#include "scrim/base/error.hpp"

namespace scrim::volume {

namespace fs = std::filesystem;

namespace {

bool has_printf_number(const std::string& name) {
  return std::regex_search(name, std::regex("%0?[0-9]*d"));
}

bool has_glob(const std::string& name) { return name.find_first_of("*?") != std::string::npos; }

// The regex that `name` (a printf pattern or a glob) stands for; group 1 is %d's number.
std::regex pattern_regex(const std::string& name) {
  std::string re;
  for (std::size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    if (c == '%' && i + 1 < name.size() && name[i + 1] == '%') {
      re += "%";
      ++i;
    } else if (c == '%') {
      std::size_t j = i + 1;
      while (j < name.size() && std::isdigit(static_cast<unsigned char>(name[j]))) ++j;
      if (j >= name.size() || name[j] != 'd')
        throw Error(cat("file pattern '", name, "': only %d and %0Nd number steps (and %% is a literal %)"));
      const std::string width = name.substr(i + 1, j - i - 1);
      re += width.size() > 1 && width[0] == '0' ? cat("([0-9]{", width.substr(1), ",})") : std::string("([0-9]+)");
      i = j;
    } else if (c == '*') {
      re += ".*";
    } else if (c == '?') {
      re += ".";
    } else if (std::string_view("\\^$.|+()[]{}").find(c) != std::string_view::npos) {
      re += cat("\\", c);
    } else {
      re += c;
    }
  }
  return std::regex(re);
}

// The last run of digits in `name` (a glob's step number), or -1.
long long last_number(const std::string& name) {
  const std::size_t end = name.find_last_of("0123456789");
  if (end == std::string::npos) return -1;
  std::size_t begin = end;
  while (begin > 0 && std::isdigit(static_cast<unsigned char>(name[begin - 1]))) --begin;
  try {
    return std::stoll(name.substr(begin, end - begin + 1));
  } catch (const std::out_of_range&) {
    return -1;
  }
}

// `pattern` with %d/%0Nd replaced by `number` (for naming a missing step).
std::string with_number(const std::string& pattern, long long number) {
  std::smatch m;
  const std::regex spec("%(0?[0-9]*)d");
  if (!std::regex_search(pattern, m, spec)) return pattern;
  char digits[64];
  std::string format(1, '%');
  format.append(m[1].str()).append("lld");
  std::snprintf(digits, sizeof digits, format.c_str(), number);
  std::string out = m.prefix().str();
  out.append(digits);
  out.append(m.suffix().str());
  return out;
}

}  // namespace

bool is_file_pattern(const std::string& file) {
  const std::string name = fs::path(file).filename().string();
  return has_printf_number(name) || has_glob(name);
}

std::vector<std::string> match_names(const std::string& pattern, const std::vector<std::string>& names,
                                     const std::string& where) {
  const bool numbered = has_printf_number(pattern);
  if (numbered && std::regex_search(pattern, std::regex("%0?[0-9]*d.*%0?[0-9]*d")))
    throw Error(cat("pattern '", pattern, "' numbers steps twice; give one %d"));
  const std::regex re = pattern_regex(pattern);
  struct Match {
    long long number;
    std::string name;
  };
  std::vector<Match> found;
  for (const std::string& name : names) {
    std::smatch m;
    if (!std::regex_match(name, m, re)) continue;
    long long number = -1;
    if (numbered) {
      try {
        number = std::stoll(m[1].str());
      } catch (const std::out_of_range&) {
        throw Error(cat("pattern '", pattern, "': the step number of '", name, "' is too large"));
      }
    } else {
      number = last_number(name);
    }
    found.push_back({number, name});
  }
  if (found.empty())
    throw Error(cat("pattern '", pattern, "' matches nothing in ", where,
                    numbered ? " (%04d matches 0000, 0001, ...; %d any number)" : ""));
  std::sort(found.begin(), found.end(),
            [](const Match& a, const Match& b) { return a.number != b.number ? a.number < b.number : a.name < b.name; });
  if (numbered && found.size() > 1) {
    long long stride = -1;
    for (std::size_t i = 1; i < found.size(); ++i) {
      const long long d = found[i].number - found[i - 1].number;
      if (d == 0)
        throw Error(cat("pattern '", pattern, "': '", found[i - 1].name, "' and '", found[i].name,
                        "' are the same step; remove one"));
      stride = stride < 0 ? d : std::min(stride, d);
    }
    for (std::size_t i = 1; i < found.size(); ++i)
      if (found[i].number - found[i - 1].number != stride)
        throw Error(cat("series '", pattern, "' in ", where, ": step '", with_number(pattern, found[i - 1].number + stride),
                        "' is missing (the steps are numbered every ", stride, " from ", found.front().number, " to ",
                        found.back().number, "); restore it, or name the steps you have with a glob"));
  }
  std::vector<std::string> out;
  for (const Match& m : found) out.push_back(m.name);
  return out;
}

std::vector<FileStep> match_file_pattern(const std::string& pattern) {
  const fs::path path(pattern);
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  if (is_file_pattern(dir.string()) && !fs::is_directory(dir))
    throw Error(cat("file pattern '", pattern, "': only the file name may hold %d or * (not its folders)"));
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw Error(cat("file pattern '", pattern, "': the folder '", dir.string(), "' does not exist"));
  std::vector<std::string> names;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file(ec)) names.push_back(e.path().filename().string());
  std::vector<FileStep> steps;
  for (const std::string& name : match_names(path.filename().string(), names, cat("folder '", dir.string(), "'")))
    steps.push_back({path.has_parent_path() ? dir / name : fs::path(name), std::nullopt});
  return steps;
}

}  // namespace scrim::volume
