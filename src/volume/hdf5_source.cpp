// HDF5 reader: one dataset of an HDF5 file — FILE.h5 (the file's only 3-D dataset) or
// FILE.h5:/group/dataset (also .hdf5, .he5, .nc4) — contiguous or chunked, compressed with any
// filter the HDF5 library can decode (deflate/gzip, shuffle, fletcher32, scale-offset, szip, or a
// plugin on HDF5_PLUGIN_PATH). Voxel types: int8 … uint32, float32, float64, in either byte order
// (HDF5 converts to the host's order while reading).
//
// Axis order. HDF5 stores arrays in C order, the last dimension varying fastest, and h5py/numpy
// users index a volume as array[z, y, x]. A dataset of shape (Z, Y, X) is therefore a grid of
// dims (X, Y, Z): element [k][j][i] is voxel (i, j, k). scrim's Volume holds x fastest, then y,
// then z (Volume::value), so a hyperslab read into it in C order needs no transpose. Trailing
// dimensions of size 1 are dropped: (Z, Y, X, 1) — one channel — is read as (Z, Y, X).
//
// Geometry, from attributes of the dataset (absent: spacing 1, origin 0):
//   spacing          3 numbers in x, y, z order (or 1 number: the same on every axis)
//   origin           3 numbers in x, y, z order
//   element_size_um  3 numbers in the dataset's axis order z, y, x (Fiji's HDF5 plugin, ilastik);
//                    read only when `spacing` is absent
//
// Parallel reads. Every rank opens the file itself and reads only its box: one hyperslab
// selection (H5Sselect_hyperslab) of exactly that box, so chunked data is decompressed chunk by
// chunk for the chunks the box touches, and nothing else is read. With parallel HDF5 and MPI
// running, the file is opened through the MPI-IO driver on MPI_COMM_SELF with independent
// transfers: read_region is called only by the ranks that own a brick, at their own pace, so a
// collective open or read over MPI_COMM_WORLD would wait forever for the ranks that never call it.
// Without MPI the default (POSIX) driver is used.
//
// HDF5's automatic error printing is turned off; every failure becomes an Error naming the file,
// the dataset and the innermost cause HDF5 recorded. HDF5 built for MPI is not thread-safe, so
// every entry into it here holds one mutex.
#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <regex>
#include <mutex>
#include <optional>
#include <utility>
#include <vector>

#ifdef SCRIM_HAVE_HDF5
#include <hdf5.h>
#endif

#include "scrim/base/strings.hpp"
#include "volume_sources.hpp"

namespace scrim::volume {

bool hdf5_available() {
#ifdef SCRIM_HAVE_HDF5
  return true;
#else
  return false;
#endif
}

#ifndef SCRIM_HAVE_HDF5

std::unique_ptr<VolumeSource> open_hdf5(const std::filesystem::path& path, const std::string&) {
  throw Error(cat(path.string(), ": this build of scrim has no HDF5 support (libhdf5 was not found when it was "
                  "configured); install libhdf5-openmpi-dev (apt-get install libhdf5-openmpi-dev) and reconfigure "
                  "(cmake -S . -B build -DSCRIM_WITH_HDF5=ON), or convert the dataset to .nrrd or .raw"));
}
std::unique_ptr<VolumeSource> open_hdf5_step(const std::filesystem::path& path, const std::string& dataset, int64_t) {
  return open_hdf5(path, dataset);
}
std::vector<std::string> hdf5_dataset_paths(const std::filesystem::path& path) {
  open_hdf5(path, "");
  return {};
}
int64_t hdf5_time_steps(const std::filesystem::path&, const std::string&) { return 0; }

#else

namespace fs = std::filesystem;

namespace {

std::mutex& hdf5_mutex() {
  static std::mutex m;
  return m;
}

// Holds the library for one entry: the mutex, and HDF5's error printing off.
class Hdf5Lock {
 public:
  Hdf5Lock() : lock_(hdf5_mutex()) { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

 private:
  std::lock_guard<std::mutex> lock_;
};

// One HDF5 identifier, closed by the matching H5?close on destruction.
class Id {
 public:
  using Closer = herr_t (*)(hid_t);
  Id() = default;
  Id(hid_t id, Closer close) : id_(id), close_(close) {}
  Id(Id&& o) noexcept : id_(std::exchange(o.id_, -1)), close_(o.close_) {}
  Id& operator=(Id&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, -1);
      close_ = o.close_;
    }
    return *this;
  }
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  ~Id() { reset(); }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }

 private:
  void reset() {
    if (id_ >= 0 && close_) close_(id_);
    id_ = -1;
  }
  hid_t id_ = -1;
  Closer close_ = nullptr;
};

herr_t collect_error(unsigned, const H5E_error2_t* e, void* data) {
  if (e && e->desc && *e->desc) static_cast<std::vector<std::string>*>(data)->push_back(e->desc);
  return 0;
}

// " (HDF5: <the innermost message on HDF5's error stack>)", or "" when the stack is empty; clears it.
std::string reason() {
  std::vector<std::string> messages;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, collect_error, &messages);
  H5Eclear2(H5E_DEFAULT);
  return messages.empty() ? std::string() : cat(" (HDF5: ", messages.back(), ")");
}

std::string shape_text(const std::vector<hsize_t>& shape) {
  std::string s = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) s += cat(i ? ", " : "", shape[i]);
  return s + (shape.size() == 1 ? ",)" : ")");
}

// The shape with trailing size-1 dimensions dropped down to 3 (for (Z, Y, X, 1) and the like).
std::vector<hsize_t> volume_shape(std::vector<hsize_t> shape) {
  while (shape.size() > 3 && shape.back() == 1) shape.pop_back();
  return shape;
}

std::vector<hsize_t> shape_of(hid_t space) {
  int rank = H5Sget_simple_extent_ndims(space);
  if (rank <= 0) return {};
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  return dims;
}

std::string type_text(hid_t type) {
  const std::size_t size = H5Tget_size(type);
  switch (H5Tget_class(type)) {
    case H5T_INTEGER: return cat(H5Tget_sign(type) == H5T_SGN_NONE ? "uint" : "int", 8 * size);
    case H5T_FLOAT: return cat("float", 8 * size);
    case H5T_STRING: return "string";
    case H5T_COMPOUND: return "compound";
    case H5T_ENUM: return "enum";
    case H5T_ARRAY: return "array";
    case H5T_VLEN: return "variable-length";
    case H5T_OPAQUE: return "opaque";
    case H5T_REFERENCE: return "reference";
    case H5T_BITFIELD: return "bitfield";
    default: return "unknown type";
  }
}

// "/group/name: shape (Z, Y, X), float32" for one dataset.
std::string describe(hid_t dataset, const std::string& path) {
  Id space(H5Dget_space(dataset), H5Sclose);
  Id type(H5Dget_type(dataset), H5Tclose);
  std::string text = cat(path, ": shape ", space.valid() ? shape_text(shape_of(space.get())) : "?", ", ",
                         type.valid() ? type_text(type.get()) : "?");
  H5Eclear2(H5E_DEFAULT);
  return text;
}

struct DatasetEntry {
  std::string path, description;
  bool volume = false;  // 3-D once trailing size-1 dimensions are dropped, of a voxel type scrim reads
};

// Whether `type` is one of scrim's voxel types (see scalar_type_of).
bool readable_type(hid_t type) {
  const std::size_t size = H5Tget_size(type);
  switch (H5Tget_class(type)) {
    case H5T_INTEGER: return size == 1 || size == 2 || size == 4;
    case H5T_FLOAT: return size == 4 || size == 8;
    default: return false;
  }
}

struct VisitState {
  std::vector<DatasetEntry> found;
  bool failed = false;
};

herr_t visit_link(hid_t group, const char* name, const H5L_info_t* info, void* data) {
  auto* state = static_cast<VisitState*>(data);
  try {
    if (info->type != H5L_TYPE_HARD) return 0;  // soft and external links may dangle
    Id object(H5Oopen(group, name, H5P_DEFAULT), H5Oclose);
    if (!object.valid() || H5Iget_type(object.get()) != H5I_DATASET) {
      H5Eclear2(H5E_DEFAULT);
      return 0;
    }
    DatasetEntry e;
    e.path = cat("/", name);
    e.description = describe(object.get(), e.path);
    Id space(H5Dget_space(object.get()), H5Sclose);
    Id type(H5Dget_type(object.get()), H5Tclose);
    e.volume = space.valid() && type.valid() && volume_shape(shape_of(space.get())).size() == 3 &&
               readable_type(type.get());
    state->found.push_back(std::move(e));
    H5Eclear2(H5E_DEFAULT);
    return 0;
  } catch (...) {
    state->failed = true;
    return -1;  // never let an exception cross HDF5's C frames
  }
}

// Every dataset reachable from the root by hard links, in name order.
std::vector<DatasetEntry> all_datasets(hid_t file) {
  VisitState state;
  H5Lvisit(file, H5_INDEX_NAME, H5_ITER_INC, visit_link, &state);
  H5Eclear2(H5E_DEFAULT);
  if (state.failed) throw std::bad_alloc();
  return state.found;
}

// Up to 20 lines "  <text>", then how many more.
std::string listing(const std::vector<std::string>& lines) {
  std::string s;
  for (std::size_t i = 0; i < lines.size() && i < 20; ++i) s += cat("\n  ", lines[i]);
  if (lines.size() > 20) s += cat("\n  ... and ", lines.size() - 20, " more");
  return s;
}

std::string volume_listing(const std::vector<DatasetEntry>& all) {
  std::vector<std::string> lines;
  for (const DatasetEntry& e : all)
    if (e.volume) lines.push_back(e.description);
  return lines.empty() ? std::string(" none") : listing(lines);
}

struct MemberState {
  std::vector<std::string> lines;
  bool failed = false;
};

herr_t list_member(hid_t group, const char* name, const H5L_info_t* info, void* data) {
  auto* state = static_cast<MemberState*>(data);
  try {
    std::string line;
    if (info->type == H5L_TYPE_SOFT) {
      line = cat(name, " (soft link)");
    } else if (info->type == H5L_TYPE_EXTERNAL) {
      line = cat(name, " (external link)");
    } else {
      Id object(H5Oopen(group, name, H5P_DEFAULT), H5Oclose);
      H5I_type_t kind = object.valid() ? H5Iget_type(object.get()) : H5I_BADID;
      if (kind == H5I_DATASET) line = describe(object.get(), name);
      else if (kind == H5I_GROUP) line = cat(name, " (group)");
      else if (kind == H5I_DATATYPE) line = cat(name, " (named datatype)");
      else line = name;
    }
    H5Eclear2(H5E_DEFAULT);
    state->lines.push_back(std::move(line));
    return 0;
  } catch (...) {
    state->failed = true;
    return -1;
  }
}

// What a group holds, one member a line.
std::string members(hid_t group) {
  MemberState state;
  H5Literate(group, H5_INDEX_NAME, H5_ITER_INC, nullptr, list_member, &state);
  H5Eclear2(H5E_DEFAULT);
  if (state.failed) throw std::bad_alloc();
  return state.lines.empty() ? std::string(" nothing") : listing(state.lines);
}

bool mpi_running() {
#if defined(SCRIM_HDF5_PARALLEL) && defined(H5_HAVE_PARALLEL)
  int initialized = 0, finalized = 0, main_thread = 0;
  MPI_Initialized(&initialized);
  MPI_Finalized(&finalized);
  // MPI runs FUNNELED: a time series' prefetch thread (app/step_prefetch) may not call MPI, so
  // it reads through the POSIX driver.
  if (initialized && !finalized) MPI_Is_thread_main(&main_thread);
  return initialized && !finalized && main_thread;
#else
  return false;
#endif
}

// How every open here reaches the file: MPI-IO on MPI_COMM_SELF while MPI runs (parallel HDF5;
// see the top of the file for why not MPI_COMM_WORLD), else HDF5's default POSIX driver.
Id file_access(const std::string& name) {
  Id fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  if (!fapl.valid()) throw Error(cat("HDF5 file '", name, "': cannot create a file access list", reason()));
#if defined(SCRIM_HDF5_PARALLEL) && defined(H5_HAVE_PARALLEL)
  if (mpi_running() && H5Pset_fapl_mpio(fapl.get(), MPI_COMM_SELF, MPI_INFO_NULL) < 0)
    throw Error(cat("HDF5 file '", name, "': cannot select the MPI-IO driver", reason()));
#endif
  return fapl;
}

// Independent transfers (each rank reads alone) when the MPI-IO driver is in use.
Id transfer(const std::string& name) {
  Id dxpl(H5Pcreate(H5P_DATASET_XFER), H5Pclose);
  if (!dxpl.valid()) throw Error(cat("HDF5 file '", name, "': cannot create a transfer list", reason()));
#if defined(SCRIM_HDF5_PARALLEL) && defined(H5_HAVE_PARALLEL)
  if (mpi_running() && H5Pset_dxpl_mpio(dxpl.get(), H5FD_MPIO_INDEPENDENT) < 0)
    throw Error(cat("HDF5 file '", name, "': cannot select independent MPI-IO transfers", reason()));
#endif
  return dxpl;
}

Id open_file(const fs::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(cat("HDF5 file '", name, "' does not exist"));
  if (fs::is_directory(path, ec)) throw Error(cat("HDF5 file '", name, "' is a directory; give a file inside it"));
  if (!std::ifstream(path, std::ios::binary))
    throw Error(cat("cannot open HDF5 file '", name, "': ", std::strerror(errno)));
#if H5_VERSION_GE(1, 12, 0)
  htri_t is_hdf5 = H5Fis_accessible(name.c_str(), H5P_DEFAULT);
#else
  htri_t is_hdf5 = H5Fis_hdf5(name.c_str());
#endif
  if (is_hdf5 == 0)
    throw Error(cat("'", name, "' is not an HDF5 file (it has no HDF5 signature at its start): is it another format "
                    "(.nrrd, .raw, .vti — rename it), or truncated before its header? `h5dump -H ", name,
                    "` shows what HDF5 sees"));
  std::string why = is_hdf5 < 0 ? reason() : "";
  Id fapl = file_access(name);
  Id file(H5Fopen(name.c_str(), H5F_ACC_RDONLY, fapl.get()), H5Fclose);
  if (file.valid()) return file;
  if (why.empty()) why = reason();
  // HDF5 says "truncated file: eof = 2000, ..., stored_eof = 20606" (whose "sblock" also holds
  // the word "lock"): the file is shorter than its superblock says.
  if (why.find("truncated file") != std::string::npos)
    throw Error(cat("HDF5 file '", name, "' is truncated", why, ": it is shorter than its header says (an interrupted "
                    "copy or download?); copy it again, or check it with `h5dump -H ", name, "`"));
  if (std::regex_search(why, std::regex("\\block")) || why.find("unable to lock") != std::string::npos)
    throw Error(cat("cannot open HDF5 file '", name, "'", why, ": another program holds it open for writing; close ",
                    "it there, or (on a file system without locks) set HDF5_USE_FILE_LOCKING=FALSE"));
  throw Error(cat("cannot open HDF5 file '", name, "'", why,
                  ": the file is truncated or corrupted; compare its size with the original's, or check it with "
                  "`h5dump -H ", name, "`"));
}

// "/a/b/c" from "a/b/c", "/a//b/c/" and the like.
std::string normalise(const std::string& dataset) {
  std::string path;
  for (const std::string& part : split(dataset, "/")) path += "/" + part;
  return path.empty() ? "/" : path;
}

// The dataset `wanted` (empty: the file's only 3-D dataset), as an absolute path inside the file.
std::string resolve(hid_t file, const std::string& name, const std::string& wanted) {
  const std::string syntax = cat("name one as ", name, ":/path/to/dataset");
  if (trim(wanted).empty()) {
    std::vector<DatasetEntry> all = all_datasets(file);
    std::vector<std::string> volumes;
    for (const DatasetEntry& e : all)
      if (e.volume) volumes.push_back(e.path);
    if (volumes.size() == 1) return volumes[0];
    if (volumes.empty()) {
      std::vector<std::string> lines;
      for (const DatasetEntry& e : all) lines.push_back(e.description);
      throw Error(cat("HDF5 file '", name, "' holds no 3-D dataset that scrim reads: scrim renders datasets of ",
                      "shape (Z, Y, X) of int8, uint8, int16, uint16, int32, uint32, float32 or float64. Its datasets:",
                      lines.empty() ? std::string(" none") : listing(lines)));
    }
    throw Error(cat("HDF5 file '", name, "' holds ", volumes.size(), " 3-D datasets; ", syntax,
                    ". The 3-D datasets:", volume_listing(all)));
  }
  const std::string path = normalise(wanted);
  if (path == "/")
    throw Error(cat("HDF5 file '", name, "': '", wanted, "' is the root group, not a dataset; ", syntax,
                    ". The 3-D datasets:", volume_listing(all_datasets(file))));
  // Walk down one link at a time: H5Lexists needs every group above to exist.
  std::string at;
  for (const std::string& part : split(path, "/")) {
    const std::string parent = at.empty() ? "/" : at;
    at += "/" + part;
    htri_t exists = H5Lexists(file, at.c_str(), H5P_DEFAULT);
    H5Eclear2(H5E_DEFAULT);
    Id object;
    if (exists > 0) object = Id(H5Oopen(file, at.c_str(), H5P_DEFAULT), H5Oclose);
    if (exists > 0 && !object.valid())
      throw Error(cat("HDF5 file '", name, "': '", at, "' cannot be opened", reason(),
                      " (a dangling link, or a damaged file)"));
    if (exists <= 0) {
      Id group(H5Gopen2(file, parent.c_str(), H5P_DEFAULT), H5Gclose);
      std::string held = group.valid() ? members(group.get()) : std::string(" ?");
      throw Error(cat("HDF5 file '", name, "' has no dataset '", path, "': group '", parent, "' has no member '", part,
                      "'. It holds:", held, "\nThe file's 3-D datasets:", volume_listing(all_datasets(file)),
                      "\n(", syntax, ")"));
    }
    H5I_type_t kind = H5Iget_type(object.get());
    if (at == path) {
      if (kind == H5I_DATASET) return path;
      if (kind == H5I_GROUP)
        throw Error(cat("HDF5 file '", name, "': '", path,
                        "' is a group, not a dataset; name a dataset in it. It holds:", members(object.get())));
      throw Error(cat("HDF5 file '", name, "': '", path, "' is not a dataset; ", syntax, ". The 3-D datasets:",
                      volume_listing(all_datasets(file))));
    }
    if (kind != H5I_GROUP)
      throw Error(cat("HDF5 file '", name, "': '", at, "' is a dataset, not a group, so '", path,
                      "' does not exist; ", syntax, ". The 3-D datasets:", volume_listing(all_datasets(file))));
  }
  throw InternalError("resolve: unreachable");
}

ScalarType scalar_type_of(hid_t type, const std::string& where) {
  const std::size_t size = H5Tget_size(type);
  const H5T_class_t kind = H5Tget_class(type);
  const std::string fix = "; convert it to one of int8, uint8, int16, uint16, int32, uint32, float32, float64 "
                          "(numpy: data.astype('float32'))";
  if (kind == H5T_INTEGER) {
    const bool is_signed = H5Tget_sign(type) != H5T_SGN_NONE;
    if (size == 1) return is_signed ? ScalarType::Int8 : ScalarType::UInt8;
    if (size == 2) return is_signed ? ScalarType::Int16 : ScalarType::UInt16;
    if (size == 4) return is_signed ? ScalarType::Int32 : ScalarType::UInt32;
    if (size == 8)
      throw Error(cat(where, ": 64-bit integer voxels (", type_text(type),
                      ") are not supported; convert the data to int32 or float64 (numpy: data.astype('float64'))"));
    throw Error(cat(where, ": ", 8 * size, "-bit integer voxels are not supported", fix));
  }
  if (kind == H5T_FLOAT) {
    if (size == 4) return ScalarType::Float32;
    if (size == 8) return ScalarType::Float64;
    throw Error(cat(where, ": ", 8 * size, "-bit floating-point voxels are not supported", fix));
  }
  if (kind == H5T_STRING) throw Error(cat(where, " holds strings, not numbers", fix));
  if (kind == H5T_COMPOUND)
    throw Error(cat(where, " holds compound records (a numpy structured type), not numbers; write the field to "
                           "render as a dataset of its own (h5py: f['v'] = records['field'])"));
  if (kind == H5T_ENUM)
    throw Error(cat(where, " holds enum values (h5py stores bool arrays as enums), not plain numbers", fix));
  throw Error(cat(where, " holds ", type_text(type), " elements, not numbers", fix));
}

hid_t memory_type(ScalarType type) {
  switch (type) {
    case ScalarType::UInt8: return H5T_NATIVE_UINT8;
    case ScalarType::Int8: return H5T_NATIVE_INT8;
    case ScalarType::UInt16: return H5T_NATIVE_UINT16;
    case ScalarType::Int16: return H5T_NATIVE_INT16;
    case ScalarType::UInt32: return H5T_NATIVE_UINT32;
    case ScalarType::Int32: return H5T_NATIVE_INT32;
    case ScalarType::Float32: return H5T_NATIVE_FLOAT;
    case ScalarType::Float64: return H5T_NATIVE_DOUBLE;
  }
  throw InternalError("memory_type: unknown ScalarType");
}

// The numbers of attribute `attr` of the dataset, or nothing when it has no such attribute.
std::optional<std::vector<double>> numbers_of(hid_t dataset, const char* attr, const std::string& where) {
  htri_t exists = H5Aexists(dataset, attr);
  if (exists <= 0) {
    H5Eclear2(H5E_DEFAULT);
    return std::nullopt;
  }
  Id a(H5Aopen(dataset, attr, H5P_DEFAULT), H5Aclose);
  Id type(a.valid() ? H5Aget_type(a.get()) : -1, H5Tclose);
  Id space(a.valid() ? H5Aget_space(a.get()) : -1, H5Sclose);
  if (!type.valid() || !space.valid())
    throw Error(cat(where, ": cannot read its attribute '", attr, "'", reason()));
  H5T_class_t kind = H5Tget_class(type.get());
  if (kind != H5T_INTEGER && kind != H5T_FLOAT)
    throw Error(cat(where, ": its attribute '", attr, "' holds ", type_text(type.get()),
                    " values; write it as numbers (h5py: ds.attrs['", attr, "'] = [1.0, 1.0, 1.0])"));
  hssize_t count = H5Sget_simple_extent_npoints(space.get());
  if (count < 1 || count > 64)
    throw Error(cat(where, ": its attribute '", attr, "' holds ", count, " values; give 3"));
  std::vector<double> v(static_cast<std::size_t>(count));
  if (H5Aread(a.get(), H5T_NATIVE_DOUBLE, v.data()) < 0)
    throw Error(cat(where, ": cannot read its attribute '", attr, "'", reason()));
  return v;
}

Grid grid_of(hid_t dataset, const std::vector<hsize_t>& shape, const std::string& where) {
  Grid g;
  g.dims = {static_cast<int64_t>(shape[2]), static_cast<int64_t>(shape[1]), static_cast<int64_t>(shape[0])};
  if (auto s = numbers_of(dataset, "spacing", where)) {
    if (s->size() == 1) g.spacing = {(*s)[0], (*s)[0], (*s)[0]};
    else if (s->size() == 3) g.spacing = {(*s)[0], (*s)[1], (*s)[2]};
    else
      throw Error(cat(where, ": its attribute 'spacing' holds ", s->size(), " values; give 3 (x, y, z) or 1"));
  } else if (auto e = numbers_of(dataset, "element_size_um", where)) {
    if (e->size() != 3)
      throw Error(cat(where, ": its attribute 'element_size_um' holds ", e->size(), " values; give 3 (z, y, x)"));
    g.spacing = {(*e)[2], (*e)[1], (*e)[0]};  // stored in the dataset's axis order, z first
  }
  if (auto o = numbers_of(dataset, "origin", where)) {
    if (o->size() != 3)
      throw Error(cat(where, ": its attribute 'origin' holds ", o->size(), " values; give 3 (x, y, z)"));
    g.origin = {(*o)[0], (*o)[1], (*o)[2]};
  }
  validate(g, where);
  return g;
}

// Throws when a filter of the dataset cannot be decoded by this HDF5 library (lzf, blosc, …).
void check_filters(hid_t dataset, const std::string& where) {
  Id dcpl(H5Dget_create_plist(dataset), H5Pclose);
  if (!dcpl.valid()) return;
  int n = H5Pget_nfilters(dcpl.get());
  for (int i = 0; i < n; ++i) {
    unsigned flags = 0, config = 0;
    std::size_t n_values = 0;
    char filter_name[128] = {};
    H5Z_filter_t id = H5Pget_filter2(dcpl.get(), static_cast<unsigned>(i), &flags, &n_values, nullptr,
                                     sizeof filter_name, filter_name, &config);
    if (id < 0) continue;
    if (H5Zfilter_avail(id) <= 0) {
      H5Eclear2(H5E_DEFAULT);
      throw Error(cat(where, " is compressed with filter ", id, filter_name[0] ? cat(" ('", filter_name, "')") : "",
                      ", which this HDF5 library cannot decode; set HDF5_PLUGIN_PATH to a folder holding the filter's "
                      "plugin, or rewrite the dataset with gzip (h5repack -f GZIP=4, or h5py: compression='gzip')"));
    }
  }
  H5Eclear2(H5E_DEFAULT);
}

class Hdf5Source final : public VolumeSource {
 public:
  // `step`: the dataset is (time, Z, Y, X) and this source reads that one time step.
  Hdf5Source(const fs::path& path, const std::string& wanted, std::optional<int64_t> step = std::nullopt)
      : path_(path), name_(path.string()), step_(step) {
    Hdf5Lock lock;
    Id file = open_file(path_);
    dataset_ = resolve(file.get(), name_, wanted);
    where_ = cat("HDF5 file '", name_, "', dataset '", dataset_, "'");
    Id ds(H5Dopen2(file.get(), dataset_.c_str(), H5P_DEFAULT), H5Dclose);
    if (!ds.valid()) throw Error(cat(where_, ": cannot open the dataset", reason(), "; the file may be damaged"));
    Id space(H5Dget_space(ds.get()), H5Sclose);
    if (!space.valid()) throw Error(cat(where_, ": cannot read its shape", reason()));
    H5S_class_t space_class = H5Sget_simple_extent_type(space.get());
    if (space_class == H5S_SCALAR || space_class == H5S_NULL)
      throw Error(cat(where_, " holds ", space_class == H5S_SCALAR ? "a single value" : "no data",
                      ", not a 3-D array; scrim renders datasets of shape (Z, Y, X)"));
    shape_ = shape_of(space.get());
    std::vector<hsize_t> per_step = shape_;
    if (step_) {
      if (shape_.size() < 4 || *step_ < 0 || static_cast<hsize_t>(*step_) >= shape_[0])
        throw Error(cat(where_, " (shape ", shape_text(shape_), "): step ", *step_, " is not one of its time steps"));
      per_step.erase(per_step.begin());
    }
    const std::vector<hsize_t> volume = volume_shape(per_step);
    if (volume.size() != 3)
      throw Error(cat(where_, " is ", shape_.size(), "-D (shape ", shape_text(shape_),
                      "); scrim renders 3-D datasets of shape (Z, Y, X) (trailing dimensions of size 1 are dropped). ",
                      shape_.size() < 3 ? "Stack 2-D images into one 3-D dataset"
                                        : "Write the 3-D part to render as a dataset of its own "
                                          "(h5py: f['v'] = a[0])"));
    if (std::find(volume.begin(), volume.end(), hsize_t{0}) != volume.end())
      throw Error(cat(where_, " holds no voxels (shape ", shape_text(shape_), ")"));
    Id type(H5Dget_type(ds.get()), H5Tclose);
    if (!type.valid()) throw Error(cat(where_, ": cannot read its type", reason()));
    ScalarType scalar = scalar_type_of(type.get(), where_);
    check_filters(ds.get(), where_);
    info_ = {grid_of(ds.get(), volume, where_), scalar, cat(name_, ":", dataset_), "hdf5"};
    if (step_) info_.name += cat(" (step ", *step_, ")");
  }

  const VolumeInfo& info() const override { return info_; }

  Volume read_region(const Box3i& requested) const override {
    const Grid& grid = info_.grid;
    const Box3i box = intersect(requested, grid.index_box());
    Volume v(grid, info_.type, box);
    if (box.empty()) return v;
    Hdf5Lock lock;
    Id file = open_file(path_);
    Id ds(H5Dopen2(file.get(), dataset_.c_str(), H5P_DEFAULT), H5Dclose);
    if (!ds.valid())
      throw Error(cat(where_, ": the dataset cannot be opened any more", reason(), "; was the file replaced?"));
    Id space(H5Dget_space(ds.get()), H5Sclose);
    if (!space.valid() || shape_of(space.get()) != shape_)
      throw Error(cat(where_, ": its shape changed since the file was opened (was ", shape_text(shape_),
                      "); was the file rewritten meanwhile?"));
    // HDF5 order is [z][y][x][1…]: the box's z range first, its x range last (see the top of the file).
    // A time step's slab is [step][z][y][x][1…]: the spatial axes one further on.
    const std::size_t z_axis = step_ ? 1 : 0;
    std::vector<hsize_t> start(shape_.size(), 0), count(shape_.size(), 1);
    if (step_) start[0] = static_cast<hsize_t>(*step_);
    for (int a = 0; a < 3; ++a) {
      start[z_axis + static_cast<std::size_t>(2 - a)] = static_cast<hsize_t>(box.lo[a]);
      count[z_axis + static_cast<std::size_t>(2 - a)] = static_cast<hsize_t>(box.hi[a] - box.lo[a]);
    }
    // One hyperslab read per slab of whole z planes of at most 1 GiB (at least one plane): MPI-IO
    // reads of 2 GiB and more fail in some MPI and HDF5 versions. Most boxes take one read.
    const int64_t plane = (box.hi.x - box.lo.x) * (box.hi.y - box.lo.y);
    const int64_t plane_bytes = plane * static_cast<int64_t>(scalar_size(info_.type));
    const int64_t slab = std::max<int64_t>(1, (int64_t{1} << 30) / plane_bytes);
    Id dxpl = transfer(name_);
    for (int64_t z = box.lo.z; z < box.hi.z; z += slab) {
      const int64_t planes = std::min(slab, box.hi.z - z);
      start[z_axis] = static_cast<hsize_t>(z);
      count[z_axis] = static_cast<hsize_t>(planes);
      // The memory space has the selection's own shape, [planes][y][x][1…] — the same bytes as a
      // flat array, but HDF5 maps chunks to memory far faster when the shapes agree (with a 1-D
      // memory space a chunked read went element by element: 7× slower at 64³ chunks).
      Id memory(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr), H5Sclose);
      if (!memory.valid() ||
          H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr) < 0)
        throw Error(cat(where_, ": cannot select box ", box, reason()));
      std::byte* at = v.bytes().data() + (z - box.lo.z) * plane_bytes;
      if (H5Dread(ds.get(), memory_type(info_.type), memory.get(), space.get(), dxpl.get(), at) < 0)
        throw Error(cat(where_, ": reading box ", box, " failed", reason(),
                        "; the file is truncated or corrupted (or a compressed chunk is damaged): check it with "
                        "`h5dump ", name_, "`, or rewrite it"));
    }
    return v;
  }

  std::vector<fs::path> files() const override { return {path_}; }

 private:
  fs::path path_;
  std::string name_, dataset_, where_;
  std::vector<hsize_t> shape_;  // the dataset's whole HDF5 shape, slowest dimension first
  std::optional<int64_t> step_;
  VolumeInfo info_;
};

}  // namespace

std::unique_ptr<VolumeSource> open_hdf5(const std::filesystem::path& path, const std::string& dataset) {
  return std::make_unique<Hdf5Source>(path, dataset);
}

std::unique_ptr<VolumeSource> open_hdf5_step(const std::filesystem::path& path, const std::string& dataset,
                                             int64_t step) {
  return std::make_unique<Hdf5Source>(path, dataset, step);
}

std::vector<std::string> hdf5_dataset_paths(const std::filesystem::path& path) {
  Hdf5Lock lock;
  Id file = open_file(path);
  std::vector<std::string> out;
  for (const DatasetEntry& e : all_datasets(file.get())) out.push_back(e.path);
  return out;
}

int64_t hdf5_time_steps(const std::filesystem::path& path, const std::string& dataset) {
  Hdf5Lock lock;
  Id file = open_file(path);
  const std::string name = normalise(dataset);
  if (H5Lexists(file.get(), name.c_str(), H5P_DEFAULT) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    return 0;  // open_hdf5 says what is wrong
  }
  Id ds(H5Dopen2(file.get(), name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!ds.valid()) {
    H5Eclear2(H5E_DEFAULT);
    return 0;
  }
  Id space(H5Dget_space(ds.get()), H5Sclose);
  if (!space.valid() || H5Sget_simple_extent_type(space.get()) != H5S_SIMPLE) return 0;
  const std::vector<hsize_t> shape = volume_shape(shape_of(space.get()));
  return shape.size() == 4 ? static_cast<int64_t>(shape[0]) : 0;
}

#endif  // SCRIM_HAVE_HDF5

}  // namespace scrim::volume
