// read_region(box) returns exactly the voxels of that box (clipped to the grid) that a whole read() holds, for every source kind, and for raw data it reads only the bytes of the box.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "scrim/base/error.hpp"
#include "scrim/volume/volume_source.hpp"
#include "test_support.hpp"
#include "volume_test_helpers.hpp"

namespace {

using scrim::Box3i;
using scrim::Vec3i;
using scrim::testing::data_path;
using scrim::testing::TempDir;
using scrim::testing::error_of;
using scrim::testing::HasText;
using scrim::testing::gzip_bytes;
using scrim::testing::write_file;
using scrim::volume::open_volume;
using scrim::volume::RawOptions;
using scrim::volume::ScalarType;
using scrim::volume::scalar_size;
using scrim::volume::Volume;
using scrim::volume::VolumeSource;
namespace fs = std::filesystem;

// The requested box clipped to [0, dims), computed here.
Box3i clip(const Box3i& b, const Vec3i& dims) {
  Box3i c;
  for (int a = 0; a < 3; ++a) {
    c.lo[a] = std::clamp<int64_t>(b.lo[a], 0, dims[a]);
    c.hi[a] = std::clamp<int64_t>(b.hi[a], 0, dims[a]);
  }
  return c;
}

// Boxes that touch faces, single voxels at corners and inside, interior boxes, whole rows and
// slabs, and boxes that stick out of the grid.
std::vector<Box3i> boxes_for(const Vec3i& d) {
  Vec3i mid{d.x / 2, d.y / 2, d.z / 2};
  return {
      {{0, 0, 0}, d},                                            // everything
      {{0, 0, 0}, {1, 1, 1}},                                    // first voxel
      {d - Vec3i{1, 1, 1}, d},                                   // last voxel
      {mid, mid + Vec3i{1, 1, 1}},                               // a single inner voxel
      {{0, 0, 0}, {std::max<int64_t>(d.x / 3, 1), std::max<int64_t>(d.y / 2, 1), std::max<int64_t>(d.z / 4, 1)}},
      {{d.x / 3, d.y / 4, d.z / 5}, {d.x - d.x / 4, d.y - d.y / 5, d.z - d.z / 3}},  // interior
      {{d.x / 2, d.y / 2, d.z / 2}, d},                           // touching the high faces
      {{0, mid.y, mid.z}, {d.x, mid.y + 1, mid.z + 1}},           // one whole row
      {{0, 0, mid.z}, {d.x, d.y, mid.z + 2}},                     // whole slices
      {{1, 0, 0}, {d.x - 1, d.y, d.z}},                           // all but the x faces
      {{-5, -3, -2}, {mid.x, mid.y, mid.z}},                      // clipped below
      {{mid.x, mid.y, mid.z}, d + Vec3i{4, 9, 1}},                // clipped above
      {{-2, 1, -7}, d + Vec3i{3, 0, 2}},                          // clipped on both sides
  };
}

// Expects `part` to be the sub-box `box` of `whole` (a whole-grid read), byte for byte.
void expect_sub_box(const Volume& whole, const Volume& part, const Box3i& box, const std::string& what) {
  ASSERT_EQ(part.region(), box) << what;
  ASSERT_EQ(part.type(), whole.type()) << what;
  ASSERT_EQ(part.grid().dims, whole.grid().dims) << what;
  const Vec3i d = whole.grid().dims, n = box.size();
  const std::size_t es = scalar_size(whole.type());
  ASSERT_EQ(part.byte_count(), static_cast<std::size_t>(n.x * n.y * n.z) * es) << what;
  for (int64_t k = 0; k < n.z; ++k)
    for (int64_t j = 0; j < n.y; ++j) {
      // One row at a time: x is contiguous on both sides.
      const std::byte* w = whole.bytes().data() + (((box.lo.z + k) * d.y + (box.lo.y + j)) * d.x + box.lo.x) * es;
      const std::byte* p = part.bytes().data() + ((k * n.y + j) * n.x) * es;
      ASSERT_EQ(std::memcmp(w, p, static_cast<std::size_t>(n.x) * es), 0)
          << what << ": box " << box << " row y=" << box.lo.y + j << " z=" << box.lo.z + k;
    }
}

void check_regions(const VolumeSource& src, const std::string& what) {
  Volume whole = src.read();
  const Vec3i d = src.info().grid.dims;
  ASSERT_EQ(whole.region(), (Box3i{{0, 0, 0}, d}));
  for (const Box3i& b : boxes_for(d)) {
    SCOPED_TRACE(what);
    expect_sub_box(whole, src.read_region(b), clip(b, d), what);
  }
}

template <typename T>
std::string le_bytes(const std::vector<T>& values) {
  std::string s(values.size() * sizeof(T), '\0');
  static_assert(std::endian::native == std::endian::little, "the tests write little-endian data");
  std::memcpy(s.data(), values.data(), s.size());
  return s;
}

// Distinct values for every voxel.
template <typename T>
std::vector<T> distinct(int64_t n) {
  std::vector<T> v;
  for (int64_t i = 0; i < n; ++i) v.push_back(static_cast<T>((i * 7919) % 30011 - 15000));
  return v;
}

TEST(Region, RawNeghipSubBoxesEqualTheWholeRead) {
  RawOptions o;
  o.dims = Vec3i{66, 66, 66};
  o.type = ScalarType::UInt8;
  check_regions(*open_volume(data_path("neghip/neghip.raw").string(), o), "neghip.raw");
}

TEST(Region, RawBigEndianFloatSubBoxesAreSwappedLikeTheWholeRead) {
  TempDir dir;
  auto v = distinct<float>(7 * 5 * 6);
  std::string le = le_bytes(v), be;
  for (std::size_t i = 0; i < le.size(); i += 4)
    for (int b = 3; b >= 0; --b) be.push_back(le[i + static_cast<std::size_t>(b)]);
  write_file(dir / "be.raw", be);
  RawOptions o;
  o.dims = Vec3i{7, 5, 6};
  o.type = ScalarType::Float32;
  o.endian = "big";
  auto src = open_volume((dir / "be.raw").string(), o);
  EXPECT_EQ(src->read().value(3, 2, 1), v[(1 * 5 + 2) * 7 + 3]);
  check_regions(*src, "big-endian raw");
}

TEST(Region, RawGzipSubBoxesEqualTheWholeRead) {
  TempDir dir;
  write_file(dir / "v.raw.gz", gzip_bytes(le_bytes(distinct<int16_t>(9 * 8 * 7))));
  RawOptions o;
  o.dims = Vec3i{9, 8, 7};
  o.type = ScalarType::Int16;
  check_regions(*open_volume((dir / "v.raw.gz").string(), o), "raw.gz");
}

TEST(Region, DetachedRawWithByteSkipSubBoxesEqualTheWholeRead) {
  TempDir dir;
  write_file(dir / "d.raw", std::string(101, '#') + le_bytes(distinct<int16_t>(11 * 7 * 5)));
  write_file(dir / "d.nhdr", "NRRD0004\ntype: short\ndimension: 3\nsizes: 11 7 5\nendian: little\n"
                             "encoding: raw\nbyte skip: 101\ndata file: d.raw\n");
  check_regions(*open_volume((dir / "d.nhdr").string()), "byte skip");
}

TEST(Region, AttachedRawWithLineSkipSubBoxesEqualTheWholeRead) {
  TempDir dir;
  write_file(dir / "a.nrrd", "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 6 5 4\nendian: little\n"
                             "encoding: raw\nline skip: 1\n\nextra line\n" +
                                 le_bytes(distinct<uint16_t>(6 * 5 * 4)));
  check_regions(*open_volume((dir / "a.nrrd").string()), "attached + line skip");
}

TEST(Region, MultiFileHeadsqSubBoxesEqualTheWholeRead) {
  check_regions(*open_volume(data_path("headsq/quarter.nhdr").string()), "headsq");
}

TEST(Region, GzipStentSubBoxesEqualTheWholeRead) {
  check_regions(*open_volume(data_path("stent/stent.nhdr").string()), "stent");
}

TEST(Region, MultiFileGzipSubBoxesEqualTheWholeRead) {
  TempDir dir;
  const Vec3i d{5, 4, 6};
  std::string all = le_bytes(distinct<int32_t>(d.x * d.y * d.z));
  const std::size_t chunk = static_cast<std::size_t>(d.x * d.y * 2) * 4;  // two slices per file
  std::string header = "NRRD0004\ntype: int32\ndimension: 3\nsizes: 5 4 6\nendian: little\nencoding: gzip\n"
                       "data file: LIST 3\n";
  for (int f = 0; f < 3; ++f) {
    write_file(dir / ("c" + std::to_string(f) + ".gz"), gzip_bytes(all.substr(f * chunk, chunk)));
    header += "c" + std::to_string(f) + ".gz\n";
  }
  write_file(dir / "c.nhdr", header);
  auto src = open_volume((dir / "c.nhdr").string());
  Volume whole = src->read();
  ASSERT_EQ(std::memcmp(whole.bytes().data(), all.data(), all.size()), 0);
  check_regions(*src, "gzip LIST");
}

TEST(Region, AsciiSubBoxesEqualTheWholeRead) {
  TempDir dir;
  std::string text;
  auto v = distinct<int16_t>(6 * 4 * 5);
  for (std::size_t i = 0; i < v.size(); ++i) text += std::to_string(v[i]) + (i % 6 == 5 ? "\n" : " ");
  write_file(dir / "t.nrrd", "NRRD0004\ntype: short\ndimension: 3\nsizes: 6 4 5\nencoding: ascii\n\n" + text);
  auto src = open_volume((dir / "t.nrrd").string());
  EXPECT_EQ(src->read().value(5, 3, 4), v.back());
  check_regions(*src, "ascii");
}

TEST(Region, FlippedAxesSubBoxesEqualTheWholeRead) {
  TempDir dir;
  write_file(dir / "f.nrrd", "NRRD0004\ntype: short\ndimension: 3\nsizes: 7 6 5\n"
                             "space directions: (-1,0,0) (0,2,0) (0,0,-3)\nspace origin: (0,0,0)\n"
                             "endian: little\nencoding: raw\n\n" +
                                 le_bytes(distinct<int16_t>(7 * 6 * 5)));
  check_regions(*open_volume((dir / "f.nrrd").string()), "flipped x and z");
  write_file(dir / "g.nrrd", "NRRD0004\ntype: short\ndimension: 3\nsizes: 7 6 5\nspacings: 1 -1 1\n"
                             "endian: little\nencoding: gzip\n\n" +
                                 gzip_bytes(le_bytes(distinct<int16_t>(7 * 6 * 5))));
  check_regions(*open_volume((dir / "g.nrrd").string()), "flipped y, gzip");
}

TEST(Region, SyntheticSubBoxesEqualTheWholeRead) {
  for (const char* spec : {"synthetic:box:13x11x9", "synthetic:sphere:12", "synthetic:marschner-lobb:10x14x8",
                           "synthetic:combustion:16"})
    check_regions(*open_volume(spec), spec);
}

TEST(Region, BoxEntirelyOutsideTheGridIsEmpty) {
  RawOptions o;
  o.dims = Vec3i{66, 66, 66};
  o.type = ScalarType::UInt8;
  auto src = open_volume(data_path("neghip/neghip.raw").string(), o);
  Volume v = src->read_region({{70, 0, 0}, {80, 10, 10}});
  EXPECT_EQ(v.voxel_count(), 0);
  EXPECT_EQ(v.byte_count(), 0u);
}

TEST(Region, SparseEightGibibyteRawReadsOnlyTheBox) {
  TempDir dir;
  const int64_t n = 2048;  // 2048³ uint8 = 8 GiB, stored sparse
  fs::path path = dir / "sparse.raw";
  int fd = ::open(path.c_str(), O_CREAT | O_RDWR | O_TRUNC, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::ftruncate(fd, n * n * n), 0);
  const Box3i box{{1000, 1500, 2032}, {1016, 1516, 2048}};  // 16³, touching the last z face
  struct Mark {
    Vec3i p;
    unsigned char value;
  };
  const Mark inside[] = {{{1000, 1500, 2032}, 11}, {{1015, 1515, 2047}, 22}, {{1007, 1509, 2040}, 33},
                         {{1015, 1500, 2032}, 44}, {{1000, 1515, 2047}, 55}};
  const Mark outside[] = {{{999, 1500, 2032}, 99}, {{1016, 1500, 2032}, 98}, {{1000, 1499, 2032}, 97},
                          {{1000, 1500, 2031}, 96}};
  auto offset = [&](const Vec3i& p) { return (p.z * n + p.y) * n + p.x; };
  for (const auto& m : inside) ASSERT_EQ(::pwrite(fd, &m.value, 1, offset(m.p)), 1);
  for (const auto& m : outside) ASSERT_EQ(::pwrite(fd, &m.value, 1, offset(m.p)), 1);
  ::close(fd);

  RawOptions o;
  o.dims = Vec3i{n, n, n};
  o.type = ScalarType::UInt8;
  auto start = std::chrono::steady_clock::now();
  auto src = open_volume(path.string(), o);
  Volume v = src->read_region(box);
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(seconds, 2.0) << "reading a 16³ box of an 8 GiB file must not touch the rest of it";
  ASSERT_EQ(v.region(), box);
  ASSERT_EQ(v.byte_count(), 16u * 16 * 16);
  int64_t nonzero = 0;
  for (int64_t k = box.lo.z; k < box.hi.z; ++k)
    for (int64_t j = box.lo.y; j < box.hi.y; ++j)
      for (int64_t i = box.lo.x; i < box.hi.x; ++i) nonzero += v.value(i, j, k) != 0;
  EXPECT_EQ(nonzero, 5);
  for (const auto& m : inside) EXPECT_EQ(v.value(m.p.x, m.p.y, m.p.z), m.value) << m.p;
  // A box that sticks out of the grid is clipped to it.
  Volume edge = src->read_region({{2040, 2040, 2040}, {2050, 2050, 2050}});
  EXPECT_EQ(edge.region(), (Box3i{{2040, 2040, 2040}, {2048, 2048, 2048}}));
}

}  // namespace
