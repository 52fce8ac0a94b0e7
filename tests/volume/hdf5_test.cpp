// HDF5 files written by h5py read back exactly (every supported type in both byte orders; contiguous, chunked and gzip+shuffle layouts; nested paths; geometry attributes), every read_region box equals that slice of the whole read, and every unusable file or dataset fails with an Error naming the file and the problem — or, in a build without HDF5, opening one says so.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "../../src/volume/volume_sources.hpp"
#include "scrim/base/error.hpp"
#include "scrim/volume/volume_source.hpp"
#include "scrim/volume/volume_series.hpp"
#include "test_support.hpp"
#include "volume_test_helpers.hpp"

namespace {

using scrim::Box3i;
using scrim::Vec3d;
using scrim::Vec3i;
using scrim::testing::error_of;
using scrim::testing::HasText;
using scrim::testing::read_file;
using scrim::testing::shell_quote;
using scrim::testing::TempDir;
using scrim::testing::write_file;
using scrim::volume::hdf5_available;
using scrim::volume::open_volume;
using scrim::volume::ScalarType;
using scrim::volume::Volume;
namespace fs = std::filesystem;

// Datasets are (Z, Y, X) = (11, 23, 37): distinct sizes, so a swapped axis cannot go unnoticed.
constexpr int64_t kX = 37, kY = 23, kZ = 11;

// The writer: value(name, x, y, z) below is the same formula, computed independently in C++.
const char* const kWriter = R"PY(
import sys, numpy as np, h5py
out = sys.argv[1]
Z, Y, X = 11, 23, 37
z, y, x = np.indices((Z, Y, X)).astype(np.float64)
def values(t):
    return {
        'uint8': x + 3 * y + 7 * z,
        'int8': x + 3 * y + 7 * z - 128,
        'uint16': x + 100 * y + 1000 * z,
        'int16': x + 100 * y + 1000 * z - 20000,
        'uint32': x + 100 * y + 10000 * z + 3000000000,
        'int32': -(x + 100 * y + 10000 * z) - 2000000000,
        'float32': x + 100 * y + 10000 * z + 0.25,
        'float64': x * 0.5 + y * 1000 + z * 1e6 + 0.125,
    }[t]
codes = {'uint8': 'u1', 'int8': 'i1', 'uint16': 'u2', 'int16': 'i2',
         'uint32': 'u4', 'int32': 'i4', 'float32': 'f4', 'float64': 'f8'}
with h5py.File(out + '/types.h5', 'w') as f:
    for t, c in codes.items():
        f['le/' + t] = values(t).astype('<' + c)
        f['be/' + t] = values(t).astype('>' + c)
v = values('float32').astype('<f4')
with h5py.File(out + '/layouts.h5', 'w') as f:
    f.create_dataset('contiguous', data=v)
    f.create_dataset('chunked', data=v, chunks=(4, 8, 16))
    f.create_dataset('gzip', data=v, chunks=(5, 7, 9), compression='gzip', compression_opts=4,
                     shuffle=True, fletcher32=True)
    f.create_dataset('gzip_be', data=values('float32').astype('>f4'), chunks=(3, 23, 37),
                     compression='gzip', shuffle=True)
with h5py.File(out + '/single.h5', 'w') as f:
    f['a/b/c/volume'] = values('int16').astype('i2')
    f['a/image'] = np.zeros((4, 5), 'f4')
    f['meta'] = np.arange(3)
    f.attrs['title'] = 'one volume'
with h5py.File(out + '/geometry.h5', 'w') as f:
    d = f.create_dataset('spacing_origin', data=values('uint8').astype('u1'))
    d.attrs['spacing'] = [0.5, 2.0, 3.0]
    d.attrs['origin'] = [-1.0, 2.0, 10.0]
    f.create_dataset('element_size', data=values('uint8').astype('u1')).attrs['element_size_um'] = [4.0, 2.0, 1.0]
    f.create_dataset('iso', data=values('uint8').astype('u1')).attrs['spacing'] = 0.75
    f.create_dataset('both', data=values('uint8').astype('u1')).attrs.update(
        {'spacing': [1.0, 1.5, 2.5], 'element_size_um': [9.0, 9.0, 9.0]})
    f.create_dataset('two_spacings', data=values('uint8').astype('u1')).attrs['spacing'] = [1.0, 2.0]
    f.create_dataset('negative', data=values('uint8').astype('u1')).attrs['spacing'] = [1.0, -1.0, 1.0]
    f.create_dataset('text', data=values('uint8').astype('u1')).attrs['spacing'] = 'one'
with h5py.File(out + '/shapes.h5', 'w') as f:
    f['two_d'] = np.zeros((23, 37), 'f4')
    f['channel'] = values('float32').astype('f4')[..., np.newaxis]
    f['four_d'] = np.zeros((2, 3, 4, 5), 'f4')
    f['five_d'] = np.zeros((2, 2, 3, 4, 5), 'f4')  # a 4-D one is a time series (issue 36)
    f.create_dataset('strings', data=np.array(list('abcdefgh'), dtype=object).reshape(2, 2, 2),
                     dtype=h5py.string_dtype())
    f['compound'] = np.zeros((2, 3, 4), dtype=[('a', 'f4'), ('b', 'i4')])
    f['int64'] = np.zeros((2, 3, 4), 'i8')
    f['float16'] = np.zeros((2, 3, 4), 'f2')
    f['bool'] = np.zeros((2, 3, 4), bool)
    f['scalar'] = 3.0
    f['empty'] = np.zeros((0, 4, 4), 'f4')
    f.create_group('grp/inner')
with h5py.File(out + '/only2d.h5', 'w') as f:
    f['image'] = np.zeros((23, 37), 'f4')
with h5py.File(out + '/lzf.h5', 'w') as f:
    f.create_dataset('v', data=v, chunks=(4, 8, 16), compression='lzf')
with h5py.File(out + '/damaged.h5', 'w') as f:
    d = f.create_dataset('v', data=v, chunks=(11, 23, 37), compression='gzip')
    info = d.id.get_chunk_info(0)
with open(out + '/damaged.h5', 'r+b') as raw:
    raw.seek(info.byte_offset + info.size // 3)
    raw.write(b'\xff\x00\x13\x37' * 64)
)PY";

double value(const std::string& type, double x, double y, double z) {
  if (type == "uint8") return x + 3 * y + 7 * z;
  if (type == "int8") return x + 3 * y + 7 * z - 128;
  if (type == "uint16") return x + 100 * y + 1000 * z;
  if (type == "int16") return x + 100 * y + 1000 * z - 20000;
  if (type == "uint32") return x + 100 * y + 10000 * z + 3000000000.0;
  if (type == "int32") return -(x + 100 * y + 10000 * z) - 2000000000.0;
  if (type == "float32") return x + 100 * y + 10000 * z + 0.25;
  if (type == "float64") return x * 0.5 + y * 1000 + z * 1e6 + 0.125;
  ADD_FAILURE() << "unknown type " << type;
  return 0;
}

// The voxels of `v` that differ from `expected(i, j, k)`, as text ("" when none), the first few.
template <typename F>
std::string mismatches(const Volume& v, F&& expected) {
  std::string out;
  int shown = 0;
  const Box3i& r = v.region();
  for (int64_t k = r.lo.z; k < r.hi.z; ++k)
    for (int64_t j = r.lo.y; j < r.hi.y; ++j)
      for (int64_t i = r.lo.x; i < r.hi.x; ++i)
        if (v.value(i, j, k) != expected(i, j, k) && shown++ < 5)
          out += scrim::cat("(", i, ",", j, ",", k, "): ", v.value(i, j, k), " vs ", expected(i, j, k), "; ");
  return out;
}

class Hdf5Files : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!hdf5_available()) return;
    dir_ = new TempDir();
    write_file(*dir_ / "writer.py", kWriter);
    std::string command = scrim::cat("/usr/bin/python3 ", shell_quote((*dir_ / "writer.py").string()), " ",
                                     shell_quote(dir_->path().string()), " 2>&1");
    writer_status_ = std::system(command.c_str());
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  void SetUp() override {
    if (!hdf5_available()) GTEST_SKIP() << "this build has no HDF5 (NoHdf5Build checks its error)";
    ASSERT_EQ(writer_status_, 0) << "the h5py writer failed (is python3-h5py installed?)";
  }
  static std::string file(const std::string& name) { return (*dir_ / name).string(); }
  static std::string spec(const std::string& name, const std::string& dataset) { return file(name) + ":" + dataset; }
  static std::string open_error(const std::string& s) {
    return error_of([&] { (void)open_volume(s)->read(); });
  }

  static TempDir* dir_;
  static int writer_status_;
};

TempDir* Hdf5Files::dir_ = nullptr;
int Hdf5Files::writer_status_ = -1;

// A build without HDF5 says how to get it; one with HDF5 names a file that is not HDF5.
TEST(Hdf5Build, OpeningAFileThatIsNotHdf5SaysWhatIsWrong) {
  TempDir dir;
  write_file(dir / "v.h5", "not read");
  std::string m = error_of([&] { (void)open_volume((dir / "v.h5").string()); });
  if (hdf5_available()) {
    EXPECT_PRED_FORMAT2(HasText, m, "v.h5");
    EXPECT_PRED_FORMAT2(HasText, m, "HDF5");
  } else {
    EXPECT_PRED_FORMAT2(HasText, m, "no HDF5");
    EXPECT_PRED_FORMAT2(HasText, m, "libhdf5-openmpi-dev");
    EXPECT_PRED_FORMAT2(HasText, m, "reconfigure");
  }
}

TEST_F(Hdf5Files, EveryTypeInBothByteOrdersReadsExactly) {
  const std::pair<const char*, ScalarType> types[] = {
      {"uint8", ScalarType::UInt8},   {"int8", ScalarType::Int8},     {"uint16", ScalarType::UInt16},
      {"int16", ScalarType::Int16},   {"uint32", ScalarType::UInt32}, {"int32", ScalarType::Int32},
      {"float32", ScalarType::Float32}, {"float64", ScalarType::Float64}};
  for (const char* order : {"le", "be"})
    for (const auto& [name, type] : types) {
      SCOPED_TRACE(scrim::cat(order, "/", name));
      auto source = open_volume(spec("types.h5", scrim::cat("/", order, "/", name)));
      EXPECT_EQ(source->info().type, type);
      EXPECT_EQ(source->info().grid.dims, (Vec3i{kX, kY, kZ}));
      Volume v = source->read();
      std::string t = name;
      EXPECT_EQ(mismatches(v, [&](int64_t i, int64_t j, int64_t k) {
                  return value(t, static_cast<double>(i), static_cast<double>(j), static_cast<double>(k));
                }),
                "");
    }
}

TEST_F(Hdf5Files, InfoNamesTheDatasetAndReadsNoVoxels) {
  auto source = open_volume(spec("layouts.h5", "chunked"));
  const auto& info = source->info();
  EXPECT_EQ(info.format, "hdf5");
  EXPECT_EQ(info.name, spec("layouts.h5", "/chunked"));
  EXPECT_EQ(info.type, ScalarType::Float32);
  EXPECT_EQ(info.grid.dims, (Vec3i{kX, kY, kZ}));
  EXPECT_EQ(info.grid.spacing, (Vec3d{1, 1, 1}));
  EXPECT_EQ(info.grid.origin, (Vec3d{0, 0, 0}));
  ASSERT_EQ(source->files().size(), 1u);
  EXPECT_EQ(source->files()[0], fs::path(file("layouts.h5")));
  // The name reopens the same dataset.
  EXPECT_EQ(open_volume(info.name)->info().grid.dims, info.grid.dims);
}

TEST_F(Hdf5Files, EveryBoxOfEveryLayoutEqualsThatSliceOfTheWholeRead) {
  const Box3i boxes[] = {
      {{3, 5, 2}, {20, 17, 9}},    {{0, 0, 0}, {1, 1, 1}},      {{36, 22, 10}, {37, 23, 11}},
      {{5, 0, 0}, {6, 23, 11}},    {{0, 7, 0}, {37, 8, 11}},    {{0, 0, 4}, {37, 23, 5}},
      {{15, 3, 1}, {33, 21, 10}},  {{0, 0, 0}, {37, 23, 11}},
  };
  for (const char* layout : {"contiguous", "chunked", "gzip", "gzip_be"}) {
    SCOPED_TRACE(layout);
    auto source = open_volume(spec("layouts.h5", scrim::cat("/", layout)));
    Volume whole = source->read();
    EXPECT_EQ(mismatches(whole, [](int64_t i, int64_t j, int64_t k) {
                return value("float32", static_cast<double>(i), static_cast<double>(j), static_cast<double>(k));
              }),
              "");
    for (const Box3i& box : boxes) {
      SCOPED_TRACE(scrim::cat("box ", box));
      Volume part = source->read_region(box);
      ASSERT_EQ(part.region(), box);
      EXPECT_EQ(mismatches(part, [&](int64_t i, int64_t j, int64_t k) { return whole.value(i, j, k); }), "");
    }
    // Boxes are clipped to the grid; an empty box reads nothing.
    Volume clipped = source->read_region({{-4, 20, -9}, {5, 99, 3}});
    EXPECT_EQ(clipped.region(), (Box3i{{0, 20, 0}, {5, 23, 3}}));
    EXPECT_EQ(mismatches(clipped, [&](int64_t i, int64_t j, int64_t k) { return whole.value(i, j, k); }), "");
    EXPECT_EQ(source->read_region({{4, 4, 4}, {4, 9, 9}}).voxel_count(), 0);
  }
}

TEST_F(Hdf5Files, NestedPathsAndTheOnly3DDataset) {
  auto expected = [](int64_t i, int64_t j, int64_t k) {
    return value("int16", static_cast<double>(i), static_cast<double>(j), static_cast<double>(k));
  };
  for (std::string s : {spec("single.h5", "/a/b/c/volume"), spec("single.h5", "a/b/c/volume"),
                        spec("single.h5", "//a/b/c/volume/"), file("single.h5")}) {
    SCOPED_TRACE(s);
    auto source = open_volume(s);
    EXPECT_EQ(source->info().name, spec("single.h5", "/a/b/c/volume"));
    EXPECT_EQ(source->info().type, ScalarType::Int16);
    EXPECT_EQ(mismatches(source->read(), expected), "");
  }
  // An empty dataset after the colon means the same as none.
  EXPECT_EQ(open_volume(spec("single.h5", ""))->info().name, spec("single.h5", "/a/b/c/volume"));
}

TEST_F(Hdf5Files, SpacingAndOriginComeFromAttributes) {
  auto grid = [&](const char* d) { return open_volume(spec("geometry.h5", d))->info().grid; };
  EXPECT_EQ(grid("/spacing_origin").spacing, (Vec3d{0.5, 2, 3}));
  EXPECT_EQ(grid("/spacing_origin").origin, (Vec3d{-1, 2, 10}));
  EXPECT_EQ(grid("/element_size").spacing, (Vec3d{1, 2, 4}));  // element_size_um is z, y, x
  EXPECT_EQ(grid("/element_size").origin, (Vec3d{0, 0, 0}));
  EXPECT_EQ(grid("/iso").spacing, (Vec3d{0.75, 0.75, 0.75}));
  EXPECT_EQ(grid("/both").spacing, (Vec3d{1, 1.5, 2.5}));  // spacing wins over element_size_um
  std::string m = open_error(spec("geometry.h5", "/two_spacings"));
  EXPECT_PRED_FORMAT2(HasText, m, "'spacing' holds 2 values");
  EXPECT_PRED_FORMAT2(HasText, m, "/two_spacings");
  m = open_error(spec("geometry.h5", "/negative"));
  EXPECT_PRED_FORMAT2(HasText, m, "must be positive");
  m = open_error(spec("geometry.h5", "/text"));
  EXPECT_PRED_FORMAT2(HasText, m, "'spacing' holds string");
}

TEST_F(Hdf5Files, ATrailingDimensionOfSizeOneIsDropped) {
  auto source = open_volume(spec("shapes.h5", "/channel"));
  EXPECT_EQ(source->info().grid.dims, (Vec3i{kX, kY, kZ}));
  Volume whole = source->read();
  EXPECT_EQ(mismatches(whole, [](int64_t i, int64_t j, int64_t k) {
              return value("float32", static_cast<double>(i), static_cast<double>(j), static_cast<double>(k));
            }),
            "");
  Box3i box{{2, 3, 4}, {30, 9, 7}};
  EXPECT_EQ(mismatches(source->read_region(box), [&](int64_t i, int64_t j, int64_t k) { return whole.value(i, j, k); }),
            "");
}

TEST_F(Hdf5Files, DatasetsThatAreNot3DNumbersAreRefused) {
  struct Case {
    const char* dataset;
    const char* text;
  };
  const Case cases[] = {
      {"/two_d", "is 2-D (shape (23, 37))"},
      {"/strings", "holds strings"},
      {"/compound", "compound"},
      {"/int64", "64-bit integer"},
      {"/float16", "16-bit floating-point"},
      {"/bool", "enum"},
      {"/scalar", "a single value"},
      {"/empty", "holds no voxels (shape (0, 4, 4))"},
      {"/grp", "is a group, not a dataset"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.dataset);
    std::string m = open_error(spec("shapes.h5", c.dataset));
    EXPECT_PRED_FORMAT2(HasText, m, c.text);
    EXPECT_PRED_FORMAT2(HasText, m, file("shapes.h5"));
    EXPECT_PRED_FORMAT2(HasText, m, c.dataset);
  }
  // The group's members are listed.
  EXPECT_PRED_FORMAT2(HasText, open_error(spec("shapes.h5", "/grp")), "inner (group)");
}

// A 4-D dataset is a time series, time first (issue 36): as a volume, its first step.
TEST_F(Hdf5Files, AFourDimensionalDatasetIsATimeSeries) {
  std::unique_ptr<scrim::volume::VolumeSeries> series = scrim::volume::open_series(spec("shapes.h5", "/four_d"));
  ASSERT_TRUE(series);
  EXPECT_EQ(series->size(), 2);
  EXPECT_EQ(series->info().grid.dims, (Vec3i{5, 4, 3}));
  EXPECT_EQ(open_volume(spec("shapes.h5", "/four_d"))->info().grid.dims, (Vec3i{5, 4, 3}));
  EXPECT_PRED_FORMAT2(HasText, open_error(spec("shapes.h5", "/five_d")), "is 5-D");
}

TEST_F(Hdf5Files, NoPathWithSeveral3DDatasetsListsThem) {
  std::string m = open_error(file("layouts.h5"));
  EXPECT_PRED_FORMAT2(HasText, m, "holds 4 3-D datasets");
  EXPECT_PRED_FORMAT2(HasText, m, "/chunked: shape (11, 23, 37), float32");
  EXPECT_PRED_FORMAT2(HasText, m, "/gzip_be");
  EXPECT_PRED_FORMAT2(HasText, m, file("layouts.h5") + ":/path/to/dataset");
}

TEST_F(Hdf5Files, NoPathWithNo3DDatasetSaysSo) {
  std::string m = open_error(file("only2d.h5"));
  EXPECT_PRED_FORMAT2(HasText, m, "holds no 3-D dataset");
  EXPECT_PRED_FORMAT2(HasText, m, "/image: shape (23, 37), float32");
}

TEST_F(Hdf5Files, AMissingPathListsWhatIsThere) {
  std::string m = open_error(spec("single.h5", "/a/b/nothing"));
  EXPECT_PRED_FORMAT2(HasText, m, "has no dataset '/a/b/nothing'");
  EXPECT_PRED_FORMAT2(HasText, m, "group '/a/b' has no member 'nothing'");
  EXPECT_PRED_FORMAT2(HasText, m, "c (group)");
  EXPECT_PRED_FORMAT2(HasText, m, "/a/b/c/volume: shape (11, 23, 37), int16");
  m = open_error(spec("single.h5", "/x/y"));
  EXPECT_PRED_FORMAT2(HasText, m, "group '/' has no member 'x'");
  EXPECT_PRED_FORMAT2(HasText, m, "meta: shape (3,), int64");
  m = open_error(spec("single.h5", "/meta/y"));
  EXPECT_PRED_FORMAT2(HasText, m, "'/meta' is a dataset, not a group");
}

TEST_F(Hdf5Files, FilesThatAreNotHdf5OrAreDamagedFailCleanly) {
  write_file(*dir_ / "text.h5", "this is not HDF5 at all, just some text\n");
  std::string m = open_error(file("text.h5"));
  EXPECT_PRED_FORMAT2(HasText, m, "is not an HDF5 file");
  EXPECT_PRED_FORMAT2(HasText, m, file("text.h5"));

  const std::string whole = read_file(*dir_ / "layouts.h5");
  for (std::size_t keep : {whole.size() / 2, std::size_t{4000}, std::size_t{600}, std::size_t{100}, std::size_t{4}}) {
    SCOPED_TRACE(scrim::cat("first ", keep, " bytes"));
    const std::string name = scrim::cat("truncated", keep, ".h5");
    write_file(*dir_ / name, whole.substr(0, keep));
    m = open_error(spec(name, "/contiguous"));
    EXPECT_PRED_FORMAT2(HasText, m, file(name));
    EXPECT_TRUE(m.find("truncated") != std::string::npos || m.find("corrupted") != std::string::npos) << m;
  }

  m = open_error(spec("damaged.h5", "/v"));
  EXPECT_PRED_FORMAT2(HasText, m, "reading box");
  EXPECT_PRED_FORMAT2(HasText, m, "corrupted");
  EXPECT_PRED_FORMAT2(HasText, m, "dataset '/v'");

  m = open_error(spec("lzf.h5", "/v"));
  EXPECT_PRED_FORMAT2(HasText, m, "cannot decode");
  EXPECT_PRED_FORMAT2(HasText, m, "gzip");
}

}  // namespace
