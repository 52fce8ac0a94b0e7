// open_series: which series a volume name stands for (see volume_series.hpp), and the steps'
// common checks. Every step opens through the ordinary readers, so each reads per brick.
#include "scrim/volume/volume_series.hpp"

#include <algorithm>
#include <cmath>

#include "file_series.hpp"
#include "scrim/base/strings.hpp"
#include "volume_sources.hpp"

namespace scrim::volume {

namespace fs = std::filesystem;

namespace {

bool same_grid(const Grid& a, const Grid& b) {
  auto close = [](double x, double y) { return std::fabs(x - y) <= 1e-9 * std::max({1.0, std::fabs(x), std::fabs(y)}); };
  for (int i = 0; i < 3; ++i)
    if (a.dims[i] != b.dims[i] || !close(a.spacing[i], b.spacing[i]) || !close(a.origin[i], b.origin[i])) return false;
  return true;
}

std::string describe(const VolumeInfo& i) {
  return cat(i.grid.dims.x, "×", i.grid.dims.y, "×", i.grid.dims.z, " ", scalar_name(i.type), ", spacing ",
             i.grid.spacing, ", origin ", i.grid.origin);
}

// FILE and what follows FILE.h5: / FILE.nc: / FILE.vti: ("" when nothing does).
struct Named {
  std::string file, inner, kind;  // kind: "hdf5", "netcdf", "vti" or ""
};

Named split_name(const std::string& spec) {
  const std::string lower = to_lower(spec);
  for (const char* ext : {".h5:", ".hdf5:", ".he5:", ".nc4:", ".nc:", ".vti:"}) {
    const std::size_t at = lower.rfind(ext);
    if (at == std::string::npos) continue;
    const std::size_t colon = at + std::string_view(ext).size() - 1;
    const std::string_view e(ext);
    return {spec.substr(0, colon), spec.substr(colon + 1), e == ".nc:" ? "netcdf" : e == ".vti:" ? "vti" : "hdf5"};
  }
  auto ends = [&](std::string_view e) { return lower.size() >= e.size() && lower.compare(lower.size() - e.size(), e.size(), e) == 0; };
  if (ends(".nc")) return {spec, "", "netcdf"};
  if (ends(".h5") || ends(".hdf5") || ends(".he5") || ends(".nc4")) return {spec, "", "hdf5"};
  return {spec, "", ""};
}

std::unique_ptr<VolumeSeries> file_series(const std::string& spec, std::vector<FileStep> found, const std::string& inner,
                                          const RawOptions& raw, const std::string& format) {
  std::vector<SeriesStep> steps;
  std::vector<fs::path> files;
  std::vector<std::string> specs;
  for (const FileStep& f : found) {
    specs.push_back(inner.empty() ? f.path.string() : cat(f.path.string(), ":", inner));
    steps.push_back({specs.back(), f.time});
    files.push_back(f.path);
  }
  auto open = [specs, raw](int64_t t) { return open_volume(specs.at(static_cast<std::size_t>(t)), raw); };
  return std::make_unique<VolumeSeries>(spec, format, std::move(steps), open, std::move(files));
}

}  // namespace

VolumeSeries::VolumeSeries(std::string name, std::string format, std::vector<SeriesStep> steps, Opener open,
                           std::vector<fs::path> files, std::optional<ValueRange> stored_range)
    : name_(std::move(name)),
      format_(std::move(format)),
      steps_(std::move(steps)),
      open_(std::move(open)),
      files_(std::move(files)),
      stored_range_(stored_range) {
  if (steps_.empty()) throw Error(cat("series '", name_, "' has no steps"));
  first_ = open_(0)->info();
}

std::unique_ptr<VolumeSource> VolumeSeries::open_step(int64_t t) const {
  if (t < 0 || t >= size()) throw Error(cat("series '", name_, "': step ", t, " is outside 0..", size() - 1));
  std::unique_ptr<VolumeSource> source;
  try {
    source = open_(t);
  } catch (const Error& e) {
    throw Error(cat("series '", name_, "', step ", t, " ('", step(t).name, "'): ", e.what()));
  }
  const VolumeInfo& i = source->info();
  if (!same_grid(i.grid, first_.grid) || i.type != first_.type)
    throw Error(cat("series '", name_, "': step ", t, " ('", step(t).name, "') is ", describe(i), ", but step 0 is ",
                    describe(first_), "; every step of a series must share its grid and voxel type"));
  return source;
}

int64_t VolumeSeries::find_step(const std::string& text, const std::string& option) const {
  const std::string value(trim(text));
  if (has_times()) {
    double t = 0;
    try {
      std::size_t used = 0;
      t = std::stod(value, &used);
      if (used != value.size()) throw std::invalid_argument(value);
    } catch (const std::exception&) {
      throw Error(cat(option, " '", text, "': not a number; '", name_, "' has times ", *steps_.front().time, " … ",
                      *steps_.back().time));
    }
    const double span = std::max(1.0, std::fabs(*steps_.back().time - *steps_.front().time));
    int64_t nearest = 0;
    for (int64_t s = 0; s < size(); ++s)
      if (std::fabs(*step(s).time - t) < std::fabs(*step(nearest).time - t)) nearest = s;
    if (std::fabs(*step(nearest).time - t) <= 1e-9 * span) return nearest;
    throw Error(cat(option, " ", text, ": '", name_, "' has no step at that time; the nearest is step ", nearest,
                    " at time ", *step(nearest).time, " (its times run from ", *steps_.front().time, " to ",
                    *steps_.back().time, ")"));
  }
  long long index = -1;
  try {
    std::size_t used = 0;
    index = std::stoll(value, &used);
    if (used != value.size()) index = -1;
  } catch (const std::exception&) {
    index = -1;
  }
  if (index < 0 || index >= size())
    throw Error(cat(option, " '", text, "': '", name_, "' has steps 0 … ", size() - 1, " (and no times); give a step index"));
  return index;
}

std::vector<int64_t> parse_step_range(const std::string& text, int64_t n, const std::string& option) {
  const std::vector<std::string> parts = split(text, ":");
  auto number = [&](const std::string& s) {
    try {
      std::size_t used = 0;
      const std::string t(trim(s));
      const long long v = std::stoll(t, &used);
      if (used == t.size()) return static_cast<int64_t>(v);
    } catch (const std::exception&) {
    }
    throw Error(cat(option, " '", text, "': '", s, "' is not a whole number; give A:B or A:B:STEP (step indices)"));
  };
  if (parts.size() < 2 || parts.size() > 3)
    throw Error(cat(option, " '", text, "': give A:B or A:B:STEP (steps A through B, inclusive)"));
  const int64_t a = number(parts[0]), b = number(parts[1]), stride = parts.size() == 3 ? number(parts[2]) : 1;
  if (a < 0 || b < a || b >= n)
    throw Error(cat(option, " ", text, ": the series has steps 0 … ", n - 1, "; give 0 ≤ A ≤ B ≤ ", n - 1));
  if (stride < 1) throw Error(cat(option, " ", text, ": STEP must be at least 1"));
  std::vector<int64_t> steps;
  for (int64_t s = a; s <= b; s += stride) steps.push_back(s);
  return steps;
}

std::unique_ptr<VolumeSeries> open_series(const std::string& spec, const RawOptions& raw) {
  if (spec.rfind("synthetic:", 0) == 0) return nullptr;
  const Named n = split_name(spec);
  std::error_code ec;
  const bool exists = fs::exists(n.file, ec);
  if (is_collection(n.file) && n.inner.empty()) {
    const std::string format = to_lower(n.file).ends_with(".pvd") ? "ParaView .pvd" : "ParaView .series";
    return file_series(spec, read_collection(n.file), "", raw, format);
  }
  if (!exists && is_file_pattern(n.file)) return file_series(spec, match_file_pattern(n.file), n.inner, raw, "file pattern");
  if (!exists) return nullptr;  // open_volume says what is missing
  if (n.kind == "hdf5" && hdf5_available() && n.inner.find('%') != std::string::npos) {
    const std::string pattern = n.inner.front() == '/' ? n.inner : "/" + n.inner;
    const std::vector<std::string> datasets = match_names(pattern, hdf5_dataset_paths(n.file), cat("'", n.file, "'"));
    std::vector<SeriesStep> steps;
    for (const std::string& d : datasets) steps.push_back({cat(n.file, ":", d), std::nullopt});
    const fs::path file = n.file;
    auto open = [file, datasets](int64_t t) { return open_hdf5(file, datasets.at(static_cast<std::size_t>(t))); };
    return std::make_unique<VolumeSeries>(spec, "HDF5 datasets", std::move(steps), open, std::vector<fs::path>{file});
  }
  if (n.kind == "hdf5" && hdf5_available() && !n.inner.empty()) {
    const int64_t count = hdf5_time_steps(n.file, n.inner);
    if (count == 0) return nullptr;
    std::vector<SeriesStep> steps;
    for (int64_t t = 0; t < count; ++t) steps.push_back({cat(spec, " (step ", t, ")"), std::nullopt});
    const fs::path file = n.file;
    const std::string dataset = n.inner;
    auto open = [file, dataset](int64_t t) { return open_hdf5_step(file, dataset, t); };
    return std::make_unique<VolumeSeries>(spec, "HDF5 (time, z, y, x)", std::move(steps), open, std::vector<fs::path>{file});
  }
  if (n.kind == "netcdf" && netcdf_available()) {
    const NetcdfVariable v = inspect_netcdf(n.file, n.inner);
    if (v.steps == 0) return nullptr;
    std::vector<SeriesStep> steps;
    for (int64_t t = 0; t < v.steps; ++t)
      steps.push_back({cat(v.name, " (step ", t, ")"),
                       v.times.empty() ? std::nullopt : std::optional<double>(v.times[static_cast<std::size_t>(t)])});
    const fs::path file = n.file;
    const std::string variable = v.name.substr(n.file.size() + 1);
    auto open = [file, variable](int64_t t) { return open_netcdf(file, variable, t); };
    return std::make_unique<VolumeSeries>(spec, "NetCDF (time, z, y, x)", std::move(steps), open,
                                          std::vector<fs::path>{file}, v.stored_range);
  }
  return nullptr;
}

}  // namespace scrim::volume
