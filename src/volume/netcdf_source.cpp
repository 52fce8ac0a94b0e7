// NetCDF reader (NetCDF-3 classic/64-bit offset and NetCDF-4, through libnetcdf): one variable of
// FILE.nc, named FILE.nc:VARIABLE (or the file's only 3-D or time-varying 3-D variable).
//
// Axes (CF conventions). A variable of dimensions (z, y, x) — or (level, lat, lon) — is a volume;
// one of (time, z, y, x) is a series of volumes, its first dimension time (the record dimension, or
// one named time/t, or whose coordinate variable has units "... since ..."). C order as in HDF5:
// the last dimension varies fastest, so dims (X, Y, Z) come from the shape reversed.
// Geometry from the coordinate variables (a 1-D variable named like its dimension): the first value
// is the origin, the constant difference the spacing; a descending axis (latitude from north to
// south, levels from the top) is presented ascending — origin its last value, grid index i the
// file's n − 1 − i — and irregular coordinates are refused (scrim renders regular grids). A
// dimension without one gets spacing 1, origin 0.
// _FillValue voxels of floating variables become NaN (then --nan-value); packed variables
// (scale_factor/add_offset) are refused rather than rendered in packed units.
//
// Every read_region is one nc_get_vara of just that box (of one time step). libnetcdf is not
// thread-safe: every entry into it here holds one mutex.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <optional>
#include <vector>

#ifdef SCRIM_HAVE_NETCDF
#include <dlfcn.h>
#include <netcdf.h>
#endif

#include "scrim/base/strings.hpp"
#include "mirrored_region.hpp"
#include "volume_sources.hpp"

namespace scrim::volume {

bool netcdf_available() {
#ifdef SCRIM_HAVE_NETCDF
  return true;
#else
  return false;
#endif
}

#ifndef SCRIM_HAVE_NETCDF

namespace {
[[noreturn]] void no_netcdf(const std::filesystem::path& path) {
  throw Error(cat(path.string(), ": this build of scrim has no NetCDF support (libnetcdf was not found when it was "
                  "configured); install libnetcdf-dev and reconfigure (-DSCRIM_WITH_NETCDF=ON), or convert the "
                  "variable to .nrrd or .h5"));
}
}  // namespace

NetcdfVariable inspect_netcdf(const std::filesystem::path& path, const std::string&) { no_netcdf(path); }
std::unique_ptr<VolumeSource> open_netcdf(const std::filesystem::path& path, const std::string&, std::optional<int64_t>) {
  no_netcdf(path);
}

#else

namespace {

std::mutex& netcdf_mutex() {
  static std::mutex m;
  return m;
}

// libnetcdf reads NetCDF-4 through its own (serial) HDF5, which prints its error stack on any
// thread but the one libnetcdf initialised on — e.g. for the attributes it merely probes. That
// HDF5 is not the one scrim links (symbol versions keep them apart), so its switch is found by
// name in the library already loaded; where none is (another layout), nothing is done.
void quiet_netcdf_hdf5() {
  using SetAuto = int (*)(int64_t, void*, void*);
  static const SetAuto set_auto = [] {
    for (const char* lib : {"libhdf5_serial.so.103", "libhdf5_serial.so"})
      if (void* h = dlopen(lib, RTLD_LAZY | RTLD_NOLOAD)) return reinterpret_cast<SetAuto>(dlsym(h, "H5Eset_auto2"));
    return SetAuto{nullptr};
  }();
  if (set_auto) set_auto(0 /* H5E_DEFAULT */, nullptr, nullptr);
}

// An open file, closed on destruction.
class NcFile {
 public:
  explicit NcFile(const std::filesystem::path& path) : name_(path.string()) {
    quiet_netcdf_hdf5();
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw Error(cat("NetCDF file '", name_, "' does not exist"));
    const int rc = nc_open(name_.c_str(), NC_NOWRITE, &id_);
    if (rc != NC_NOERR)
      throw Error(cat("cannot open NetCDF file '", name_, "' (NetCDF: ", nc_strerror(rc),
                      "): is it truncated or another format? `ncdump -h ", name_, "` shows what NetCDF sees"));
  }
  ~NcFile() { nc_close(id_); }
  NcFile(const NcFile&) = delete;
  NcFile& operator=(const NcFile&) = delete;
  int id() const { return id_; }
  const std::string& name() const { return name_; }
  void check(int rc, const std::string& what) const {
    if (rc != NC_NOERR) throw Error(cat("NetCDF file '", name_, "': ", what, " (NetCDF: ", nc_strerror(rc), ")"));
  }

 private:
  std::string name_;
  int id_ = -1;
};

std::string join(const std::vector<std::string>& parts, const char* separator) {
  std::string s;
  for (const std::string& p : parts) s += (s.empty() ? "" : separator) + p;
  return s;
}

std::string var_name(const NcFile& f, int var) {
  char name[NC_MAX_NAME + 1] = {};
  f.check(nc_inq_varname(f.id(), var, name), "cannot read a variable's name");
  return name;
}

std::vector<int> dims_of(const NcFile& f, int var) {
  int n = 0;
  f.check(nc_inq_varndims(f.id(), var, &n), "cannot read a variable's dimensions");
  std::vector<int> dims(static_cast<std::size_t>(n));
  if (n > 0) f.check(nc_inq_vardimid(f.id(), var, dims.data()), "cannot read a variable's dimensions");
  return dims;
}

std::string dim_name(const NcFile& f, int dim) {
  char name[NC_MAX_NAME + 1] = {};
  f.check(nc_inq_dimname(f.id(), dim, name), "cannot read a dimension's name");
  return name;
}

std::size_t dim_length(const NcFile& f, int dim) {
  std::size_t n = 0;
  f.check(nc_inq_dimlen(f.id(), dim, &n), "cannot read a dimension's length");
  return n;
}

std::optional<std::string> text_attribute(const NcFile& f, int var, const char* attr) {
  nc_type type;
  std::size_t len = 0;
  if (nc_inq_att(f.id(), var, attr, &type, &len) != NC_NOERR || type != NC_CHAR) return std::nullopt;
  std::string s(len, '\0');
  f.check(nc_get_att_text(f.id(), var, attr, s.data()), cat("cannot read attribute ", attr));
  return s;
}

std::optional<std::vector<double>> number_attribute(const NcFile& f, int var, const char* attr) {
  nc_type type;
  std::size_t len = 0;
  if (nc_inq_att(f.id(), var, attr, &type, &len) != NC_NOERR || type == NC_CHAR || type == NC_STRING || len == 0)
    return std::nullopt;
  std::vector<double> v(len);
  f.check(nc_get_att_double(f.id(), var, attr, v.data()), cat("cannot read attribute ", attr));
  return v;
}

// The coordinate variable of `dim` (a 1-D variable named like it), or -1.
int coordinate_variable(const NcFile& f, int dim) {
  int var = -1;
  if (nc_inq_varid(f.id(), dim_name(f, dim).c_str(), &var) != NC_NOERR) return -1;
  const std::vector<int> d = dims_of(f, var);
  return d.size() == 1 && d[0] == dim ? var : -1;
}

std::vector<double> coordinate_values(const NcFile& f, int var, std::size_t n) {
  std::vector<double> v(n);
  if (n > 0) f.check(nc_get_var_double(f.id(), var, v.data()), "cannot read a coordinate variable");
  return v;
}

bool is_time_dimension(const NcFile& f, int dim) {
  int unlimited = -1;
  nc_inq_unlimdim(f.id(), &unlimited);
  const std::string name = to_lower(dim_name(f, dim));
  if (dim == unlimited || name == "time" || name == "t") return true;
  const int var = coordinate_variable(f, dim);
  const auto units = var >= 0 ? text_attribute(f, var, "units") : std::nullopt;
  return units && units->find(" since ") != std::string::npos;
}

std::optional<ScalarType> scalar_type_of(nc_type t) {
  switch (t) {
    case NC_BYTE: return ScalarType::Int8;
    case NC_UBYTE: return ScalarType::UInt8;
    case NC_SHORT: return ScalarType::Int16;
    case NC_USHORT: return ScalarType::UInt16;
    case NC_INT: return ScalarType::Int32;
    case NC_UINT: return ScalarType::UInt32;
    case NC_FLOAT: return ScalarType::Float32;
    case NC_DOUBLE: return ScalarType::Float64;
    default: return std::nullopt;
  }
}

// The variables that are volumes (3-D, or 4-D with time first) of a readable type.
std::vector<std::string> volume_variables(const NcFile& f) {
  int n = 0;
  f.check(nc_inq_nvars(f.id(), &n), "cannot list its variables");
  std::vector<std::string> out;
  for (int v = 0; v < n; ++v) {
    nc_type t;
    f.check(nc_inq_vartype(f.id(), v, &t), "cannot read a variable's type");
    const std::vector<int> d = dims_of(f, v);
    if (scalar_type_of(t) && (d.size() == 3 || (d.size() == 4 && is_time_dimension(f, d[0])))) out.push_back(var_name(f, v));
  }
  return out;
}

struct Layout {
  int var = -1;
  std::string variable, name;  // VARIABLE, FILE.nc:VARIABLE
  std::vector<int> dims;     // the variable's dimensions, slowest first
  bool timed = false;        // dims[0] is time
  VolumeInfo info;
  int64_t steps = 1;
  std::vector<double> times;  // the time coordinate, when there is one
  std::optional<ValueRange> stored_range;
  std::optional<double> fill;
  AxisFlips flip{false, false, false};  // axes whose coordinates descend
};

Layout layout_of(const NcFile& f, const std::string& wanted) {
  Layout l;
  std::string variable = wanted;
  if (variable.empty()) {
    const std::vector<std::string> all = volume_variables(f);
    if (all.size() != 1)
      throw Error(cat("NetCDF file '", f.name(), "' holds ", all.empty() ? "no" : std::to_string(all.size()),
                      " 3-D (or time, z, y, x) variables", all.empty() ? "" : cat(" (", join(all, ", "), ")"),
                      "; name one as ", f.name(), ":VARIABLE"));
    variable = all[0];
  }
  l.variable = variable;
  l.name = cat(f.name(), ":", variable);
  if (nc_inq_varid(f.id(), variable.c_str(), &l.var) != NC_NOERR) {
    const std::vector<std::string> all = volume_variables(f);
    throw Error(cat("NetCDF file '", f.name(), "' has no variable '", variable, "'; its volumes: ",
                    all.empty() ? "none" : join(all, ", ")));
  }
  l.dims = dims_of(f, l.var);
  nc_type t;
  f.check(nc_inq_vartype(f.id(), l.var, &t), "cannot read the variable's type");
  const std::optional<ScalarType> type = scalar_type_of(t);
  if (!type) throw Error(cat(l.name, ": its type is not one scrim reads (int8 … uint32, float, double)"));
  l.timed = l.dims.size() == 4 && is_time_dimension(f, l.dims[0]);
  if (l.dims.size() != 3 && !l.timed) {
    std::vector<std::string> names;
    for (int d : l.dims) names.push_back(dim_name(f, d));
    throw Error(cat(l.name, " has dimensions (", join(names, ", "),
                    "); scrim renders (z, y, x) volumes, or (time, z, y, x) series with time first"));
  }
  if (number_attribute(f, l.var, "scale_factor") || number_attribute(f, l.var, "add_offset"))
    throw Error(cat(l.name, " is packed (scale_factor/add_offset); scrim does not unpack it: write it unpacked ",
                    "(ncpdq -U in.nc out.nc)"));
  const std::size_t first = l.timed ? 1 : 0;
  Grid& g = l.info.grid;
  for (int a = 0; a < 3; ++a) {
    const int dim = l.dims[first + static_cast<std::size_t>(2 - a)];
    const std::size_t n = dim_length(f, dim);
    g.dims[a] = static_cast<int64_t>(n);
    const int coord = coordinate_variable(f, dim);
    if (coord < 0 || n == 0) continue;
    const std::vector<double> c = coordinate_values(f, coord, n);
    g.origin[a] = c[0];
    if (n < 2) continue;
    const double step = c[1] - c[0];
    const std::string axis = dim_name(f, dim);
    if (!(step != 0) || !std::isfinite(step))
      throw Error(cat(l.name, ": coordinate '", axis, "' repeats its first value (", c[0], ", ", c[1],
                      "); scrim renders regular grids: give the axis distinct, evenly spaced coordinates"));
    for (std::size_t i = 1; i < n; ++i)
      if (std::fabs((c[i] - c[i - 1]) - step) > 1e-6 * std::fabs(step))
        throw Error(cat(l.name, ": coordinate '", axis, "' is irregular (", c[i - 1], " → ", c[i], " after a step of ",
                        step, "); scrim renders regular grids: resample it onto a uniform grid first"));
    g.spacing[a] = std::fabs(step);
    if (step < 0) {
      g.origin[a] = c[n - 1];
      l.flip[static_cast<std::size_t>(a)] = true;
    }
  }
  validate(g, l.name);
  l.info.type = *type;
  l.info.name = l.name;
  l.info.format = "netcdf";
  if (l.timed) {
    l.steps = static_cast<int64_t>(dim_length(f, l.dims[0]));
    if (const int coord = coordinate_variable(f, l.dims[0]); coord >= 0)
      l.times = coordinate_values(f, coord, static_cast<std::size_t>(l.steps));
  }
  for (const char* attr : {"actual_range", "valid_range"})
    if (auto r = number_attribute(f, l.var, attr); r && r->size() == 2 && (*r)[0] <= (*r)[1]) {
      l.stored_range = ValueRange{(*r)[0], (*r)[1]};
      break;
    }
  if (auto fill = number_attribute(f, l.var, "_FillValue"); fill && is_floating(*type)) l.fill = (*fill)[0];
  return l;
}

class NetcdfSource final : public VolumeSource {
 public:
  NetcdfSource(const std::filesystem::path& path, const std::string& variable, std::optional<int64_t> step)
      : path_(path) {
    std::lock_guard<std::mutex> lock(netcdf_mutex());
    NcFile f(path_);
    layout_ = layout_of(f, variable);
    info_ = layout_.info;
    if (layout_.timed && !step)
      throw Error(cat(layout_.name, " has ", layout_.steps, " time steps; pick one (--time T)"));
    if (step) {
      if (!layout_.timed) throw Error(cat(layout_.name, " has no time dimension"));
      if (*step < 0 || *step >= layout_.steps)
        throw Error(cat(layout_.name, ": step ", *step, " is outside 0..", layout_.steps - 1));
      step_ = *step;
      info_.name = cat(layout_.name, " (step ", *step, ")");
    }
  }

  const VolumeInfo& info() const override { return info_; }

  Volume read_region(const Box3i& requested) const override {
    const Box3i box = intersect(requested, info_.grid.index_box());
    Volume v(info_.grid, info_.type, box);
    if (box.empty()) return v;
    std::vector<std::size_t> start, count;
    if (layout_.timed) {
      start.push_back(static_cast<std::size_t>(step_));
      count.push_back(1);
    }
    const Box3i file_box = file_order_box(box, info_.grid.dims, layout_.flip);
    for (int a = 2; a >= 0; --a) {
      start.push_back(static_cast<std::size_t>(file_box.lo[a]));
      count.push_back(static_cast<std::size_t>(file_box.hi[a] - file_box.lo[a]));
    }
    {
      std::lock_guard<std::mutex> lock(netcdf_mutex());
      NcFile f(path_);
      int var = -1;
      f.check(nc_inq_varid(f.id(), layout_.variable.c_str(), &var),
              cat("the variable of ", layout_.name, " cannot be found any more; was the file replaced?"));
      const int rc = nc_get_vara(f.id(), var, start.data(), count.data(), v.bytes().data());
      if (rc != NC_NOERR)
        throw Error(cat(info_.name, ": reading box ", box, " failed (NetCDF: ", nc_strerror(rc),
                        "); the file is truncated or corrupted: check it with `ncdump -h ", path_.string(), "`"));
    }
    if (layout_.fill) replace_fill(v, *layout_.fill);
    if (layout_.flip[0] || layout_.flip[1] || layout_.flip[2]) return mirrored_region(v, info_.grid, box, layout_.flip);
    return v;
  }

  std::vector<std::filesystem::path> files() const override { return {path_}; }

 private:
  static void replace_fill(Volume& v, double fill) {
    dispatch(v.type(), [&](auto tag) {
      using T = decltype(tag);
      if constexpr (std::is_floating_point_v<T>) {
        T* p = v.data<T>();
        const T f = static_cast<T>(fill), nan = std::numeric_limits<T>::quiet_NaN();
        for (int64_t i = 0, n = v.voxel_count(); i < n; ++i)
          if (p[i] == f) p[i] = nan;
      }
    });
  }

  std::filesystem::path path_;
  Layout layout_;
  VolumeInfo info_;
  int64_t step_ = 0;
};

}  // namespace

NetcdfVariable inspect_netcdf(const std::filesystem::path& path, const std::string& variable) {
  std::lock_guard<std::mutex> lock(netcdf_mutex());
  NcFile f(path);
  const Layout l = layout_of(f, variable);
  return {l.name, l.timed ? l.steps : 0, l.times, l.stored_range};
}

std::unique_ptr<VolumeSource> open_netcdf(const std::filesystem::path& path, const std::string& variable,
                                          std::optional<int64_t> step) {
  return std::make_unique<NetcdfSource>(path, variable, step);
}

#endif  // SCRIM_HAVE_NETCDF

}  // namespace scrim::volume
