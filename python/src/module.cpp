// _scrim: the C++ side of the Python module (python/scrim/__init__.py is the API users see).
// Arrays cross without copies where the layout allows: a C-contiguous volume is read in place
// (each rank copies only its brick region out of it, as any reader would); the image comes back
// as a numpy array over the renderer's own buffer.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scrim/app/block_render.hpp"
#include "scrim/app/embedded_render.hpp"
#include "scrim/app/embedded_session.hpp"
#include "scrim/app/scattered_volume.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/comm/communicator.hpp"
#include "scrim/composite/compositor.hpp"
#include "scrim/scene/presets.hpp"
#include "scrim/volume/volume_series.hpp"  // read_volume(time=)
#include "scrim/volume/volume_source.hpp"

namespace py = pybind11;
using namespace scrim;

namespace {

volume::ScalarType scalar_type_of(const py::dtype& dt) {
  const char kind = dt.kind();
  const auto size = dt.itemsize();
  if (kind == 'u' && size == 1) return volume::ScalarType::UInt8;
  if (kind == 'i' && size == 1) return volume::ScalarType::Int8;
  if (kind == 'u' && size == 2) return volume::ScalarType::UInt16;
  if (kind == 'i' && size == 2) return volume::ScalarType::Int16;
  if (kind == 'u' && size == 4) return volume::ScalarType::UInt32;
  if (kind == 'i' && size == 4) return volume::ScalarType::Int32;
  if (kind == 'f' && size == 4) return volume::ScalarType::Float32;
  if (kind == 'f' && size == 8) return volume::ScalarType::Float64;
  throw py::type_error(cat("scrim renders uint8, int8, uint16, int16, uint32, int32, float32 and float64 volumes, not ",
                           dt.attr("name").cast<std::string>(), "; convert the array with .astype(numpy.float32)"));
}

py::dtype dtype_of(volume::ScalarType t) {
  switch (t) {
    case volume::ScalarType::UInt8: return py::dtype::of<uint8_t>();
    case volume::ScalarType::Int8: return py::dtype::of<int8_t>();
    case volume::ScalarType::UInt16: return py::dtype::of<uint16_t>();
    case volume::ScalarType::Int16: return py::dtype::of<int16_t>();
    case volume::ScalarType::UInt32: return py::dtype::of<uint32_t>();
    case volume::ScalarType::Int32: return py::dtype::of<int32_t>();
    case volume::ScalarType::Float32: return py::dtype::of<float>();
    case volume::ScalarType::Float64: return py::dtype::of<double>();
  }
  throw InternalError("unknown ScalarType");
}

Vec3d vec3(const std::vector<double>& v, const char* what) {
  if (v.size() != 3) throw py::value_error(cat(what, " needs three numbers (x, y, z)"));
  return {v[0], v[1], v[2]};
}

// The caller's communicator (an mpi4py communicator's Fortran handle), duplicated so that
// scrim's messages never meet the caller's; freed when the render returns.
struct DupComm {
  MPI_Comm comm = MPI_COMM_NULL;
  explicit DupComm(std::optional<int64_t> f_handle) {
    if (!f_handle) return;
    int initialised = 0;
    MPI_Initialized(&initialised);
    if (!initialised) throw Error("comm= was given but MPI is not initialised; import mpi4py.MPI first");
    MPI_Comm_dup(MPI_Comm_f2c(static_cast<MPI_Fint>(*f_handle)), &comm);
  }
  ~DupComm() {
    if (comm != MPI_COMM_NULL) MPI_Comm_free(&comm);
  }
  comm::Communicator communicator() const {
    return comm == MPI_COMM_NULL ? comm::Communicator::local() : comm::Communicator(comm);
  }
};

// An image (moved to the heap) as an H×W×4 float32 array that owns it.
py::array to_numpy(image::Image image) {
  if (!(image.rect() == image.full_rect())) image = image.expanded();
  auto* owned = new image::Image(std::move(image));
  py::capsule free(owned, [](void* p) { delete static_cast<image::Image*>(p); });
  const auto H = static_cast<py::ssize_t>(owned->height()), W = static_cast<py::ssize_t>(owned->width());
  return py::array_t<float>({H, W, py::ssize_t{4}},
                            {W * 4 * py::ssize_t(sizeof(float)), 4 * py::ssize_t(sizeof(float)), py::ssize_t(sizeof(float))},
                            owned->floats().data(), free);
}

// A rank's piece of a volume, read in place from the array (which must outlive the source).
std::unique_ptr<volume::VolumeSource> piece_source(const py::array& array, const std::vector<int64_t>& global_zyx,
                                                   const std::vector<int64_t>& offset_zyx,
                                                   const std::vector<double>& spacing, const std::vector<double>& origin) {
  if (array.ndim() != 3) throw py::value_error("the volume must be a 3-D array indexed [z, y, x]");
  if (!(array.flags() & py::array::c_style)) throw py::value_error("the volume array must be C-contiguous");
  volume::Grid grid{{global_zyx.at(2), global_zyx.at(1), global_zyx.at(0)}, vec3(spacing, "spacing"),
                    vec3(origin, "origin")};
  const Vec3i lo{offset_zyx.at(2), offset_zyx.at(1), offset_zyx.at(0)};
  const Vec3i n{array.shape(2), array.shape(1), array.shape(0)};
  Box3i piece{lo, lo + n};
  if (voxel_count(piece) == 0) piece = Box3i{};
  return std::make_unique<app::ScatteredVolume>(
      grid, scalar_type_of(array.dtype()), piece, array.data(),
      cat("array:", array.dtype().attr("name").cast<std::string>(), "[", grid.dims.z, ",", grid.dims.y, ",", grid.dims.x, "]"));
}

py::object render(const std::vector<std::string>& args, std::optional<py::array> array,
                  std::vector<int64_t> global_zyx, std::vector<int64_t> offset_zyx, std::vector<double> spacing,
                  std::vector<double> origin, std::optional<int64_t> comm_handle, bool verbose) {
  std::unique_ptr<volume::VolumeSource> source;
  if (array) source = piece_source(*array, global_zyx, offset_zyx, spacing, origin);
  const DupComm comm(comm_handle);
  image::Image image;
  {
    py::gil_scoped_release unlocked;
    image = app::render_embedded({args, verbose}, std::move(source), comm.communicator());
  }
  if (image.width() == 0) return py::none();
  return to_numpy(std::move(image));
}

// scrim.render(blocks=[...]): this rank's blocks rendered where they lie (app::render_blocks).
// `offsets_zyx[i]` places arrays[i] in the whole field of shape `global_zyx`; a rank with no
// blocks passes no arrays and may pass an empty shape.
py::object render_blocks(const std::vector<std::string>& args, const std::vector<py::array>& arrays,
                         const std::vector<std::vector<int64_t>>& offsets_zyx, std::vector<int64_t> global_zyx,
                         std::vector<double> spacing, std::vector<double> origin, std::optional<int64_t> comm_handle,
                         bool verbose) {
  if (arrays.size() != offsets_zyx.size()) throw py::value_error("blocks: one offset per block array");
  app::BlockField field;
  if (!arrays.empty()) {
    field.grid = {{global_zyx.at(2), global_zyx.at(1), global_zyx.at(0)}, vec3(spacing, "spacing"), vec3(origin, "origin")};
    field.type = scalar_type_of(arrays.front().dtype());
  }
  for (std::size_t i = 0; i < arrays.size(); ++i) {
    const py::array& a = arrays[i];
    if (a.ndim() != 3) throw py::value_error("every block must be a 3-D array indexed [z, y, x]");
    if (!(a.flags() & py::array::c_style)) throw py::value_error("every block array must be C-contiguous");
    if (scalar_type_of(a.dtype()) != field.type) throw py::value_error("every block of a field must have the same dtype");
    const std::vector<int64_t>& o = offsets_zyx[i];
    if (o.size() != 3) throw py::value_error("a block's offset needs three numbers (z, y, x)");
    const Vec3i lo{o[2], o[1], o[0]};
    field.blocks.push_back({Box3i{lo, lo + Vec3i{a.shape(2), a.shape(1), a.shape(0)}}, a.data()});
  }
  field.name = "blocks";
  const DupComm comm(comm_handle);
  image::Image image;
  app::BlockRenderReport r;
  {
    py::gil_scoped_release unlocked;
    image = app::render_blocks({args, verbose}, field, comm.communicator(), &r);
  }
  py::dict report(py::arg("ghost_bytes_sent") = r.ghost_bytes_sent, py::arg("ghost_bytes_received") = r.ghost_bytes_received,
                  py::arg("ghost_bytes_copied") = r.ghost_bytes_copied, py::arg("pieces") = r.pieces,
                  py::arg("passes") = r.passes, py::arg("ghost_s") = r.ghost_s, py::arg("render_s") = r.render_s,
                  py::arg("composite_s") = r.composite_s, py::arg("composite_bytes_sent") = r.composite.bytes_sent);
  report["direct_send"] = r.direct_send;  // the passes went in one round of direct send (--fragments)
  return py::make_tuple(image.width() == 0 ? py::object(py::none()) : to_numpy(std::move(image)), report);
}

// A whole volume (or the box lo..hi, x,y,z) from a file: the array [z, y, x], spacing, origin.
py::tuple read_volume(const std::string& spec, std::optional<std::vector<int64_t>> box_xyz, std::optional<std::string> time) {
  std::unique_ptr<volume::VolumeSource> source;
  if (time) {  // one step of a time series (volume_series.hpp): its time value, or its index
    std::unique_ptr<volume::VolumeSeries> series = volume::open_series(spec);
    if (!series) throw Error(cat("time=: '", spec, "' is a single volume, not a time series"));
    source = series->open_step(series->find_step(*time, "time="));
  } else {
    source = volume::open_volume(spec);
  }
  const volume::Grid& grid = source->info().grid;
  Box3i box = grid.index_box();
  if (box_xyz) {
    if (box_xyz->size() != 6) throw py::value_error("box needs six numbers: x0, y0, z0, x1, y1, z1");
    box = {{(*box_xyz)[0], (*box_xyz)[1], (*box_xyz)[2]}, {(*box_xyz)[3], (*box_xyz)[4], (*box_xyz)[5]}};
    if (box.empty() || !grid.index_box().contains(box))
      throw Error(cat("box ", box, " is empty or reaches outside the volume's grid ", grid.index_box()));
  }
  volume::Volume v;
  {
    py::gil_scoped_release unlocked;
    v = source->read_region(box);
  }
  const Vec3i n = v.extent();
  const auto item = static_cast<py::ssize_t>(volume::scalar_size(v.type()));
  auto* owned = new volume::Volume(std::move(v));
  py::capsule free(owned, [](void* p) { delete static_cast<volume::Volume*>(p); });
  py::array a(dtype_of(owned->type()), {py::ssize_t(n.z), py::ssize_t(n.y), py::ssize_t(n.x)},
              {py::ssize_t(n.y * n.x) * item, py::ssize_t(n.x) * item, item}, owned->bytes().data(), free);
  return py::make_tuple(a, py::make_tuple(grid.spacing.x, grid.spacing.y, grid.spacing.z),
                        py::make_tuple(grid.origin.x, grid.origin.y, grid.origin.z), source->info().format,
                        py::make_tuple(grid.dims.z, grid.dims.y, grid.dims.x));
}

// scrim.Session's C++ half: the duplicated communicator lives as long as the session that uses
// it; the Python half keeps the arrays alive.
class Session {
 public:
  Session(const std::vector<std::string>& args, std::optional<py::array> array, std::vector<int64_t> global_zyx,
          std::vector<int64_t> offset_zyx, std::vector<double> spacing, std::vector<double> origin,
          std::optional<int64_t> comm_handle, bool verbose)
      : comm_(std::make_unique<DupComm>(comm_handle)), world_(comm_->communicator()) {
    std::unique_ptr<volume::VolumeSource> source;
    if (array) source = piece_source(*array, global_zyx, offset_zyx, spacing, origin);
    py::gil_scoped_release unlocked;
    session_ = std::make_unique<app::EmbeddedSession>(app::EmbeddedOptions{args, verbose}, std::move(source), world_);
  }
  std::vector<std::string> configure(const std::vector<std::string>& args) {
    py::gil_scoped_release unlocked;
    return session_->configure(args);
  }
  py::object render() {
    image::Image image;
    {
      py::gil_scoped_release unlocked;
      image = session_->render();
    }
    if (image.width() == 0) return py::none();
    return to_numpy(std::move(image));
  }
  void replace_volume(const py::array& array, std::vector<int64_t> global_zyx, std::vector<int64_t> offset_zyx,
                      std::vector<double> spacing, std::vector<double> origin) {
    std::unique_ptr<volume::VolumeSource> source = piece_source(array, global_zyx, offset_zyx, spacing, origin);
    py::gil_scoped_release unlocked;
    session_->replace_volume(std::move(source));
  }
  void close() { session_.reset(); }

 private:
  std::unique_ptr<DupComm> comm_;
  comm::Communicator world_;
  std::unique_ptr<app::EmbeddedSession> session_;
};

}  // namespace

PYBIND11_MODULE(_scrim, m) {
  m.doc() = "scrim's C++ core (use the scrim package)";
  m.attr("__version__") = SCRIM_VERSION;

  py::register_exception<Error>(m, "Error", PyExc_RuntimeError);
  m.def("render", &render, py::arg("args"), py::arg("array"), py::arg("global_shape"), py::arg("offset"),
        py::arg("spacing"), py::arg("origin"), py::arg("comm"), py::arg("verbose"));
  m.def("render_blocks", &render_blocks, py::arg("args"), py::arg("arrays"), py::arg("offsets"), py::arg("global_shape"),
        py::arg("spacing"), py::arg("origin"), py::arg("comm"), py::arg("verbose"));
  m.def("read_volume", &read_volume, py::arg("spec"), py::arg("box") = py::none(), py::arg("time") = py::none());
  py::class_<Session>(m, "Session")
      .def(py::init<const std::vector<std::string>&, std::optional<py::array>, std::vector<int64_t>, std::vector<int64_t>,
                    std::vector<double>, std::vector<double>, std::optional<int64_t>, bool>(),
           py::arg("args"), py::arg("array"), py::arg("global_shape"), py::arg("offset"), py::arg("spacing"),
           py::arg("origin"), py::arg("comm"), py::arg("verbose"))
      .def("configure", &Session::configure, py::arg("args"))
      .def("render", &Session::render)
      .def("replace_volume", &Session::replace_volume, py::arg("array"), py::arg("global_shape"), py::arg("offset"),
           py::arg("spacing"), py::arg("origin"))
      .def("close", &Session::close);
  m.def("presets", [] { return scene::builtin_preset_names(); });
  m.def("compositors", [] {
    py::list out;
    for (const composite::CompositorInfo& c : composite::registry())
      out.append(py::dict(py::arg("name") = c.name, py::arg("description") = c.description,
                          py::arg("source") = c.source));
    return out;
  });
}
