// ParaView's collections of time steps:
//   .series  {"file-series-version": "1.0", "files": [{"name": "a_0.vti", "time": 0}, ...]}
//   .pvd     <VTKFile type="Collection"><Collection><DataSet timestep="0" file="a_0.vti"/>...
// File names are relative to the collection's folder. One part per time step: a .pvd with several
// parts (blocks) per step is refused. Steps are sorted by time; two steps at one time are refused.
#include <algorithm>
#include <fstream>
#include <regex>
#include <sstream>

#include <nlohmann/json.hpp>

#include "file_series.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"

namespace scrim::volume {

namespace fs = std::filesystem;

namespace {

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(cat("cannot read the series '", file.string(), "'"));
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<FileStep> read_series_json(const fs::path& file) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_text(file));
  } catch (const nlohmann::json::exception& e) {
    throw Error(cat("series '", file.string(), "' is not valid JSON (", e.what(), ")"));
  }
  if (!j.is_object() || !j.contains("files") || !j["files"].is_array())
    throw Error(cat("series '", file.string(), "' has no \"files\" list; ParaView's .series is ",
                    R"({"file-series-version": "1.0", "files": [{"name": "a.vti", "time": 0}, ...]})"));
  std::vector<FileStep> steps;
  for (const nlohmann::json& f : j["files"]) {
    if (!f.is_object() || !f.contains("name") || !f["name"].is_string())
      throw Error(cat("series '", file.string(), "': entry ", steps.size(), " of \"files\" has no \"name\""));
    FileStep s{f["name"].get<std::string>(), std::nullopt};
    if (f.contains("time")) {
      if (!f["time"].is_number())
        throw Error(cat("series '", file.string(), "': the \"time\" of '", s.path.string(), "' is not a number"));
      s.time = f["time"].get<double>();
    }
    steps.push_back(std::move(s));
  }
  return steps;
}

// The value of attribute `name` in a tag's text, or "".
std::string attribute(const std::string& tag, const std::string& name) {
  std::smatch m;
  if (std::regex_search(tag, m, std::regex("\\b" + name + "\\s*=\\s*(\"([^\"]*)\"|'([^']*)')")))
    return m[2].matched ? m[2].str() : m[3].str();
  return "";
}

std::vector<FileStep> read_pvd(const fs::path& file) {
  const std::string text = read_text(file);
  if (text.find("Collection") == std::string::npos)
    throw Error(cat("'", file.string(), "' is not a VTK collection (.pvd: <VTKFile type=\"Collection\">)"));
  std::vector<FileStep> steps;
  std::vector<std::string> parts;
  const std::regex dataset("<DataSet\\b[^>]*>");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), dataset); it != std::sregex_iterator(); ++it) {
    const std::string tag = it->str();
    const std::string name = attribute(tag, "file");
    if (name.empty()) throw Error(cat("'", file.string(), "': a <DataSet> has no file=\"...\""));
    FileStep s{name, std::nullopt};
    if (const std::string t = attribute(tag, "timestep"); !t.empty()) {
      try {
        s.time = std::stod(t);
      } catch (const std::exception&) {
        throw Error(cat("'", file.string(), "': timestep=\"", t, "\" of '", name, "' is not a number"));
      }
    }
    steps.push_back(std::move(s));
    parts.push_back(attribute(tag, "part"));
  }
  if (steps.empty()) throw Error(cat("'", file.string(), "' lists no <DataSet file=\"...\"/>"));
  for (const std::string& p : parts)
    if (!p.empty() && p != parts.front())
      throw Error(cat("'", file.string(), "' has several parts (blocks) per time step; scrim renders one volume per "
                      "step: give a collection of one part"));
  return steps;
}

}  // namespace

bool is_collection(const std::string& file) {
  const std::string lower = to_lower(file);
  auto ends = [&](std::string_view e) { return lower.size() >= e.size() && lower.compare(lower.size() - e.size(), e.size(), e) == 0; };
  return ends(".series") || ends(".pvd");
}

std::vector<FileStep> read_collection(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) throw Error(cat("series '", file.string(), "' does not exist"));
  std::vector<FileStep> steps = to_lower(file.string()).ends_with(".pvd") ? read_pvd(file) : read_series_json(file);
  if (steps.empty()) throw Error(cat("series '", file.string(), "' lists no files"));
  const bool timed = steps.front().time.has_value();
  for (const FileStep& s : steps)
    if (s.time.has_value() != timed)
      throw Error(cat("series '", file.string(), "': some steps have a time and others not; give every step one"));
  if (timed) {
    std::stable_sort(steps.begin(), steps.end(), [](const FileStep& a, const FileStep& b) { return *a.time < *b.time; });
    for (std::size_t i = 1; i < steps.size(); ++i)
      if (*steps[i].time == *steps[i - 1].time)
        throw Error(cat("series '", file.string(), "': '", steps[i - 1].path.string(), "' and '", steps[i].path.string(),
                        "' have the same time ", *steps[i].time, "; give each step its own"));
  }
  const fs::path dir = file.parent_path();
  for (std::size_t i = 0; i < steps.size(); ++i) {
    if (steps[i].path.is_relative()) steps[i].path = dir / steps[i].path;
    if (!fs::exists(steps[i].path, ec))
      throw Error(cat("series '", file.string(), "': step ", i, " ('", steps[i].path.string(), "') does not exist"));
  }
  return steps;
}

}  // namespace scrim::volume
