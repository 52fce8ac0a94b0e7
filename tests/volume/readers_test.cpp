// Every reader (raw, raw.gz, NRRD in all its supported forms, the shipped datasets) yields the right dims, type, spacing, origin and voxel values, the expected values being read from the files independently.
#include <gtest/gtest.h>
#include <zlib.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "scrim/base/error.hpp"
#include "scrim/volume/volume_source.hpp"
#include "test_support.hpp"
#include "volume_test_helpers.hpp"

namespace {

using scrim::Box3i;
using scrim::Vec3d;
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
using scrim::volume::Volume;
namespace fs = std::filesystem;

// `n` bytes of `path` starting at `offset`, read with plain iostreams.
std::vector<unsigned char> bytes_at(const fs::path& path, int64_t offset, std::size_t n) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in) << "cannot open " << path;
  in.seekg(offset);
  std::vector<unsigned char> b(n);
  in.read(reinterpret_cast<char*>(b.data()), static_cast<std::streamsize>(n));
  EXPECT_EQ(in.gcount(), static_cast<std::streamsize>(n)) << path << " offset " << offset;
  return b;
}

int16_t le_int16(const unsigned char* b) {
  return static_cast<int16_t>(static_cast<uint16_t>(b[0] | (b[1] << 8)));
}

float le_float(const unsigned char* b) {
  uint32_t u = uint32_t{b[0]} | (uint32_t{b[1]} << 8) | (uint32_t{b[2]} << 16) | (uint32_t{b[3]} << 24);
  return std::bit_cast<float>(u);
}

// Little-endian bytes of `values`, built byte by byte (independent of the host order).
template <typename T>
std::string le_bytes(const std::vector<T>& values) {
  std::string s;
  for (T v : values) {
    using U = std::conditional_t<sizeof(T) == 1, uint8_t,
                                 std::conditional_t<sizeof(T) == 2, uint16_t,
                                                    std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>>>;
    U u = std::bit_cast<U>(v);
    for (std::size_t i = 0; i < sizeof(T); ++i) s.push_back(static_cast<char>((u >> (8 * i)) & 0xff));
  }
  return s;
}

template <typename T>
std::string be_bytes(const std::vector<T>& values) {
  std::string le = le_bytes(values), be;
  for (std::size_t i = 0; i < le.size(); i += sizeof(T))
    for (std::size_t b = 0; b < sizeof(T); ++b) be.push_back(le[i + sizeof(T) - 1 - b]);
  return be;
}

void write_gzip(const fs::path& path, const std::string& bytes) {
  gzFile gz = gzopen(path.c_str(), "wb");
  ASSERT_NE(gz, nullptr);
  ASSERT_EQ(gzwrite(gz, bytes.data(), static_cast<unsigned>(bytes.size())), static_cast<int>(bytes.size()));
  ASSERT_EQ(gzclose(gz), Z_OK);
}

// Values 0..n-1 scaled, as type T.
template <typename T>
std::vector<T> ramp(int64_t n, double scale = 1, double offset = 0) {
  std::vector<T> v;
  for (int64_t i = 0; i < n; ++i) v.push_back(static_cast<T>(offset + scale * static_cast<double>(i)));
  return v;
}

// Expects every voxel of the whole-volume `v` (x fastest) to equal `expected`.
template <typename T>
void expect_values(const Volume& v, const std::vector<T>& expected) {
  Vec3i d = v.grid().dims;
  ASSERT_EQ(v.voxel_count(), static_cast<int64_t>(expected.size()));
  for (int64_t k = 0; k < d.z; ++k)
    for (int64_t j = 0; j < d.y; ++j)
      for (int64_t i = 0; i < d.x; ++i)
        ASSERT_EQ(v.value(i, j, k), static_cast<double>(expected[static_cast<std::size_t>((k * d.y + j) * d.x + i)]))
            << "voxel " << i << "," << j << "," << k;
}

// ---------------------------------------------------------------------------------------------
// The shared datasets.

TEST(SharedDatasets, NeghipNhdrLoadsAs66CubedUint8WithFileValues) {
  fs::path raw = data_path("neghip/neghip.raw");
  auto src = open_volume(data_path("neghip/neghip.nhdr").string());
  EXPECT_EQ(src->info().format, "nrrd");
  EXPECT_EQ(src->info().grid.dims, (Vec3i{66, 66, 66}));
  EXPECT_EQ(src->info().type, ScalarType::UInt8);
  EXPECT_EQ(src->info().grid.spacing, (Vec3d{1, 1, 1}));
  Volume v = src->read();
  EXPECT_EQ(v.region(), (Box3i{{0, 0, 0}, {66, 66, 66}}));
  ASSERT_EQ(v.byte_count(), 287496u);
  const Vec3i probes[] = {{0, 0, 0}, {33, 33, 33}, {65, 65, 65}, {10, 40, 20}, {50, 12, 31}, {20, 33, 45}};
  bool any_nonzero = false;
  for (const Vec3i& p : probes) {
    int64_t offset = (p.z * 66 + p.y) * 66 + p.x;
    double expected = bytes_at(raw, offset, 1)[0];
    any_nonzero |= expected != 0;
    EXPECT_EQ(v.value(p.x, p.y, p.z), expected) << p;
  }
  EXPECT_TRUE(any_nonzero) << "probes should hit some structure";
  // And the whole of it, byte for byte.
  std::string file = scrim::testing::read_file(raw);
  ASSERT_EQ(file.size(), v.byte_count());
  EXPECT_EQ(std::memcmp(file.data(), v.bytes().data(), file.size()), 0);
}

TEST(SharedDatasets, NeghipRawWithDimsAndTypeOptionsMatchesTheFile) {
  fs::path raw = data_path("neghip/neghip.raw");
  RawOptions o;
  o.dims = Vec3i{66, 66, 66};
  o.type = ScalarType::UInt8;
  o.spacing = {0.5, 2, 3};
  o.origin = {-1, 4, 7};
  auto src = open_volume(raw.string(), o);
  EXPECT_EQ(src->info().format, "raw");
  EXPECT_EQ(src->info().grid.dims, (Vec3i{66, 66, 66}));
  EXPECT_EQ(src->info().grid.spacing, (Vec3d{0.5, 2, 3}));
  EXPECT_EQ(src->info().grid.origin, (Vec3d{-1, 4, 7}));
  Volume v = src->read();
  for (Vec3i p : {Vec3i{33, 33, 33}, Vec3i{1, 2, 3}, Vec3i{65, 0, 64}, Vec3i{20, 33, 45}})
    EXPECT_EQ(v.value(p.x, p.y, p.z), bytes_at(raw, (p.z * 66 + p.y) * 66 + p.x, 1)[0]) << p;
}

TEST(SharedDatasets, HydrogenLoadsAs64CubedFloat32WithFileValues) {
  fs::path raw = data_path("hydrogen/hydrogen.raw");
  auto src = open_volume(data_path("hydrogen/hydrogen.nhdr").string());
  EXPECT_EQ(src->info().grid.dims, (Vec3i{64, 64, 64}));
  EXPECT_EQ(src->info().type, ScalarType::Float32);
  EXPECT_EQ(src->info().grid.spacing, (Vec3d{1, 1, 1}));
  Volume v = src->read();
  ASSERT_EQ(v.byte_count(), 64u * 64 * 64 * 4);
  bool any_nonzero = false;
  for (Vec3i p : {Vec3i{0, 0, 0}, Vec3i{32, 32, 32}, Vec3i{31, 30, 40}, Vec3i{63, 63, 63}, Vec3i{20, 44, 32}}) {
    int64_t index = (p.z * 64 + p.y) * 64 + p.x;
    float expected = le_float(bytes_at(raw, index * 4, 4).data());
    any_nonzero |= expected != 0;
    EXPECT_EQ(v.value(p.x, p.y, p.z), static_cast<double>(expected)) << p;
  }
  EXPECT_TRUE(any_nonzero);
}

TEST(SharedDatasets, HeadsqLoadsFrom93SliceFilesWithAnisotropicSpacing) {
  auto src = open_volume(data_path("headsq/quarter.nhdr").string());
  EXPECT_EQ(src->info().grid.dims, (Vec3i{64, 64, 93}));
  EXPECT_EQ(src->info().type, ScalarType::Int16);
  EXPECT_EQ(src->info().grid.spacing, (Vec3d{3.2, 3.2, 1.5}));
  EXPECT_EQ(src->files().size(), 94u);  // 93 slices and the header
  Volume v = src->read();
  bool any_nonzero = false;
  for (Vec3i p : {Vec3i{0, 0, 0}, Vec3i{32, 32, 0}, Vec3i{32, 32, 46}, Vec3i{10, 50, 92}, Vec3i{63, 63, 92},
                  Vec3i{40, 20, 60}, Vec3i{31, 31, 1}}) {
    fs::path slice = data_path("headsq/quarter." + std::to_string(p.z + 1));
    int16_t expected = le_int16(bytes_at(slice, (p.y * 64 + p.x) * 2, 2).data());
    any_nonzero |= expected != 0;
    EXPECT_EQ(v.value(p.x, p.y, p.z), expected) << p;
  }
  EXPECT_TRUE(any_nonzero);
}

TEST(SharedDatasets, StentLoadsFromGzipWithFileValues) {
  auto src = open_volume(data_path("stent/stent.nhdr").string());
  EXPECT_EQ(src->info().grid.dims, (Vec3i{128, 128, 256}));
  EXPECT_EQ(src->info().type, ScalarType::Int16);
  EXPECT_EQ(src->info().grid.spacing, (Vec3d{1, 1, 1}));
  Volume v = src->read();
  // Decompress independently with zlib.
  std::vector<unsigned char> all(128u * 128 * 256 * 2 + 16);
  gzFile gz = gzopen(data_path("stent/stent.raw.gz").c_str(), "rb");
  ASSERT_NE(gz, nullptr);
  int got = gzread(gz, all.data(), static_cast<unsigned>(all.size()));
  gzclose(gz);
  ASSERT_EQ(got, 128 * 128 * 256 * 2);
  bool any_nonzero = false;
  for (Vec3i p : {Vec3i{0, 0, 0}, Vec3i{64, 64, 128}, Vec3i{127, 127, 255}, Vec3i{70, 60, 200},
                  Vec3i{50, 80, 30}, Vec3i{64, 64, 10}}) {
    int64_t index = (p.z * 128 + p.y) * 128 + p.x;
    int16_t expected = le_int16(all.data() + index * 2);
    any_nonzero |= expected != 0;
    EXPECT_EQ(v.value(p.x, p.y, p.z), expected) << p;
  }
  EXPECT_TRUE(any_nonzero);
  // Whole volume, on a little-endian host, byte for byte.
  if constexpr (std::endian::native == std::endian::little) {
    EXPECT_EQ(std::memcmp(all.data(), v.bytes().data(), v.byte_count()), 0);
  }
}

// ---------------------------------------------------------------------------------------------
// Headerless raw.

TEST(RawReader, BigEndianInt16AndFloatAreSwappedToNative) {
  TempDir dir;
  std::vector<int16_t> shorts = {1, -2, 300, -32768, 32767, 0x1234, -1, 7};
  write_file(dir / "s.raw", be_bytes(shorts));
  RawOptions o;
  o.dims = Vec3i{2, 2, 2};
  o.type = ScalarType::Int16;
  o.endian = "big";
  expect_values(open_volume((dir / "s.raw").string(), o)->read(), shorts);

  std::vector<float> floats = {1.5f, -2.25f, 1e10f, -0.0f, 3.0e-5f, 42.0f};
  write_file(dir / "f.raw", be_bytes(floats));
  o.dims = Vec3i{3, 2, 1};
  o.type = ScalarType::Float32;
  expect_values(open_volume((dir / "f.raw").string(), o)->read(), floats);

  std::vector<double> doubles = {1.0 / 3, -1e300, 5};
  write_file(dir / "d.raw", be_bytes(doubles));
  o.dims = Vec3i{1, 1, 3};
  o.type = ScalarType::Float64;
  expect_values(open_volume((dir / "d.raw").string(), o)->read(), doubles);
}

TEST(RawReader, LittleEndianUint16IsReadAsIs) {
  TempDir dir;
  std::vector<uint16_t> v = {0, 1, 0xff00, 0x00ff, 65535, 1234};
  write_file(dir / "u.raw", le_bytes(v));
  RawOptions o;
  o.dims = Vec3i{3, 1, 2};
  o.type = ScalarType::UInt16;
  expect_values(open_volume((dir / "u.raw").string(), o)->read(), v);
}

TEST(RawReader, GzipRawIsDecompressed) {
  TempDir dir;
  auto values = ramp<int16_t>(5 * 4 * 3, -7, 100);
  write_gzip(dir / "v.raw.gz", le_bytes(values));
  RawOptions o;
  o.dims = Vec3i{5, 4, 3};
  o.type = ScalarType::Int16;
  auto src = open_volume((dir / "v.raw.gz").string(), o);
  EXPECT_EQ(src->info().grid.dims, (Vec3i{5, 4, 3}));
  expect_values(src->read(), values);
}

TEST(RawReader, HeaderSkipSkipsTheLeadingBytes) {
  TempDir dir;
  auto values = ramp<uint8_t>(4 * 3 * 2, 3, 1);
  write_file(dir / "h.raw", std::string("HEADER!") + le_bytes(values));
  RawOptions o;
  o.dims = Vec3i{4, 3, 2};
  o.type = ScalarType::UInt8;
  o.header_skip = 7;
  expect_values(open_volume((dir / "h.raw").string(), o)->read(), values);
}

// ---------------------------------------------------------------------------------------------
// NRRD forms, each with a file written here.

TEST(NrrdReader, AttachedRawHeaderIsFollowedByItsData) {
  TempDir dir;
  auto values = ramp<int16_t>(3 * 2 * 2, 11, -50);
  write_file(dir / "a.nrrd", "NRRD0004\n# comment\ntype: short\ndimension: 3\nsizes: 3 2 2\n"
                             "spacings: 0.5 0.25 2\nendian: little\nencoding: raw\n\n" +
                                 le_bytes(values));
  auto src = open_volume((dir / "a.nrrd").string());
  EXPECT_EQ(src->info().grid.dims, (Vec3i{3, 2, 2}));
  EXPECT_EQ(src->info().type, ScalarType::Int16);
  EXPECT_EQ(src->info().grid.spacing, (Vec3d{0.5, 0.25, 2}));
  expect_values(src->read(), values);
}

TEST(NrrdReader, AttachedGzipIsDecompressed) {
  TempDir dir;
  auto values = ramp<float>(4 * 4 * 3, 0.5, -3);
  write_file(dir / "g.nrrd", "NRRD0005\ntype: float\ndimension: 3\nsizes: 4 4 3\nendian: little\n"
                             "encoding: gzip\n\n" +
                                 gzip_bytes(le_bytes(values)));
  auto src = open_volume((dir / "g.nrrd").string());
  EXPECT_EQ(src->info().type, ScalarType::Float32);
  expect_values(src->read(), values);
}

TEST(NrrdReader, DetachedByteSkipSkipsBytesOfTheDataFile) {
  TempDir dir;
  auto values = ramp<uint16_t>(2 * 3 * 4, 1000, 5);
  write_file(dir / "d.raw", std::string(13, 'x') + le_bytes(values));
  write_file(dir / "d.nhdr", "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 2 3 4\nendian: little\n"
                             "encoding: raw\nbyte skip: 13\ndata file: d.raw\n");
  expect_values(open_volume((dir / "d.nhdr").string())->read(), values);
}

TEST(NrrdReader, LineSkipSkipsTextLinesOfTheDataFile) {
  TempDir dir;
  auto values = ramp<uint8_t>(3 * 3 * 3, 7, 2);
  write_file(dir / "l.raw", "first text line\nsecond one\n" + le_bytes(values));
  write_file(dir / "l.nhdr", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 3 3 3\nencoding: raw\n"
                             "line skip: 2\ndata file: ./l.raw\n");
  expect_values(open_volume((dir / "l.nhdr").string())->read(), values);
}

TEST(NrrdReader, ByteSkipMinusOneTakesTheDataFromTheEndOfTheFile) {
  TempDir dir;
  auto values = ramp<int32_t>(2 * 2 * 3, -100000, 7);
  write_file(dir / "m.raw", std::string(37, '\x5a') + le_bytes(values));
  write_file(dir / "m.nhdr", "NRRD0004\ntype: int\ndimension: 3\nsizes: 2 2 3\nendian: little\n"
                             "encoding: raw\nbyte skip: -1\ndata file: m.raw\n");
  auto src = open_volume((dir / "m.nhdr").string());
  EXPECT_EQ(src->info().type, ScalarType::Int32);
  expect_values(src->read(), values);
}

TEST(NrrdReader, DataFileListReadsOneSlicePerFile) {
  TempDir dir;
  auto values = ramp<int16_t>(4 * 3 * 3, 3, -20);
  std::string all = le_bytes(values);
  const std::size_t slice = 4 * 3 * 2;
  fs::create_directory(dir / "sub");
  write_file(dir / "sub/zero.bin", all.substr(0, slice));
  write_file(dir / "one.bin", all.substr(slice, slice));
  write_file(dir / "two.bin", all.substr(2 * slice, slice));
  write_file(dir / "list.nhdr", "NRRD0004\ntype: int16\ndimension: 3\nsizes: 4 3 3\nendian: little\n"
                                "encoding: raw\ndata file: LIST\nsub/zero.bin\none.bin\ntwo.bin\n");
  auto src = open_volume((dir / "list.nhdr").string());
  EXPECT_EQ(src->files().size(), 4u);
  expect_values(src->read(), values);
}

TEST(NrrdReader, DataFileListWithSubdimSplitsIntoChunksOfThatDimension) {
  TempDir dir;
  // Subdim 3: two files, each a 3-D chunk of two z slices.
  auto values = ramp<uint8_t>(2 * 2 * 4, 5, 1);
  std::string all = le_bytes(values);
  write_file(dir / "c0.raw", all.substr(0, 8));
  write_file(dir / "c1.raw", all.substr(8, 8));
  write_file(dir / "c.nhdr", "NRRD0004\ntype: uint8_t\ndimension: 3\nsizes: 2 2 4\nencoding: raw\n"
                             "data file: LIST 3\nc0.raw\nc1.raw\n");
  expect_values(open_volume((dir / "c.nhdr").string())->read(), values);

  // Subdim 1: one file per row (2×3 rows of 4 voxels).
  auto rows = ramp<uint8_t>(4 * 2 * 3, 2, 9);
  std::string r = le_bytes(rows);
  std::string header = "NRRD0004\ntype: unsigned char\ndimension: 3\nsizes: 4 2 3\nencoding: raw\n"
                       "data file: LIST 1\n";
  for (int f = 0; f < 6; ++f) {
    write_file(dir / ("row" + std::to_string(f)), r.substr(static_cast<std::size_t>(f) * 4, 4));
    header += "row" + std::to_string(f) + "\n";
  }
  write_file(dir / "rows.nhdr", header);
  expect_values(open_volume((dir / "rows.nhdr").string())->read(), rows);
}

TEST(NrrdReader, PrintfDataFileWithZeroPaddingAndNegativeStep) {
  TempDir dir;
  auto values = ramp<float>(2 * 2 * 3, 1.25, -2);
  std::string all = le_bytes(values);
  // Slice z = 0 is in s.003, z = 1 in s.002, z = 2 in s.001.
  write_file(dir / "s.003", all.substr(0, 16));
  write_file(dir / "s.002", all.substr(16, 16));
  write_file(dir / "s.001", all.substr(32, 16));
  write_file(dir / "p.nhdr", "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 3\nendian: little\n"
                             "encoding: raw\ndata file: s.%03d 3 1 -1\n");
  auto src = open_volume((dir / "p.nhdr").string());
  std::vector<fs::path> files = src->files();
  ASSERT_GE(files.size(), 3u);
  EXPECT_EQ(files[0].filename(), "s.003");
  EXPECT_EQ(files[2].filename(), "s.001");
  expect_values(src->read(), values);
}

TEST(NrrdReader, GzipByteSkipSkipsDecodedBytesAndLineSkipSkipsStoredLines) {
  TempDir dir;
  auto values = ramp<int16_t>(3 * 2 * 2, -9, 40);
  // byte skip counts decompressed bytes.
  write_gzip(dir / "b.gz", std::string(6, '\x7f') + le_bytes(values));
  write_file(dir / "b.nhdr", "NRRD0004\ntype: short\ndimension: 3\nsizes: 3 2 2\nendian: little\n"
                             "encoding: gzip\nbyte skip: 6\ndata file: b.gz\n");
  expect_values(open_volume((dir / "b.nhdr").string())->read(), values);
  // line skip counts lines of the file as stored, before the compressed data.
  write_file(dir / "l.gz", "a text line\nanother\n" + gzip_bytes(le_bytes(values)));
  write_file(dir / "l.nhdr", "NRRD0004\ntype: short\ndimension: 3\nsizes: 3 2 2\nendian: little\n"
                             "encoding: gz\nline skip: 2\ndata file: l.gz\n");
  expect_values(open_volume((dir / "l.nhdr").string())->read(), values);
}

TEST(NrrdReader, ConcatenatedGzipMembersAreOneStream) {
  TempDir dir;
  auto values = ramp<uint16_t>(4 * 4 * 4, 97, 3);
  std::string all = le_bytes(values);
  write_file(dir / "c.raw.gz", gzip_bytes(all.substr(0, 50)) + gzip_bytes(all.substr(50, 51)) +
                                   gzip_bytes(all.substr(101)));
  RawOptions o;
  o.dims = Vec3i{4, 4, 4};
  o.type = ScalarType::UInt16;
  expect_values(open_volume((dir / "c.raw.gz").string(), o)->read(), values);
}

TEST(NrrdReader, ZeroPaddingAfterTheLastGzipMemberIsIgnored) {
  // gzip itself accepts trailing zero bytes (tape-block padding); so do we.
  TempDir dir;
  auto values = ramp<uint16_t>(4 * 4 * 4, 31, 1);
  std::string all = le_bytes(values);
  write_file(dir / "p.raw.gz", gzip_bytes(all.substr(0, 60)) + gzip_bytes(all.substr(60)) + std::string(512, '\0'));
  RawOptions o;
  o.dims = Vec3i{4, 4, 4};
  o.type = ScalarType::UInt16;
  expect_values(open_volume((dir / "p.raw.gz").string(), o)->read(), values);
}

TEST(NrrdReader, AsciiDataFileListReadsEveryFile) {
  TempDir dir;
  write_file(dir / "a0.txt", "1 2\n3 4\n");
  write_file(dir / "a1.txt", "5, 6, 7, 8\n");
  write_file(dir / "a.nhdr", "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nencoding: ascii\n"
                             "data file: LIST\na0.txt\na1.txt\n");
  expect_values(open_volume((dir / "a.nhdr").string())->read(), ramp<float>(8, 1, 1));
}

TEST(NrrdReader, EndianBigIsSwapped) {
  TempDir dir;
  std::vector<int32_t> values = {1, -1, 0x01020304, -123456789, 0, 65536, 7, 8};
  write_file(dir / "b.raw", be_bytes(values));
  write_file(dir / "b.nhdr", "NRRD0004\ntype: signed int\ndimension: 3\nsizes: 2 2 2\nendian: big\n"
                             "encoding: raw\ndata file: b.raw\n");
  expect_values(open_volume((dir / "b.nhdr").string())->read(), values);
}

TEST(NrrdReader, AsciiEncodingParsesNumbers) {
  TempDir dir;
  std::vector<double> values = {1.5, -2, 3e2, 0, 0.125, -7.75, 42, 1e-3};
  write_file(dir / "t.nrrd", "NRRD0004\ntype: double\ndimension: 3\nsizes: 2 2 2\nencoding: ascii\n\n"
                             "1.5 -2\n3e2 0\n  0.125\t-7.75\n42\n1e-3\n");
  auto src = open_volume((dir / "t.nrrd").string());
  EXPECT_EQ(src->info().type, ScalarType::Float64);
  expect_values(src->read(), values);

  // Detached, integer, with a line skip.
  write_file(dir / "t.txt", "skip me\n-5 4 -3\n2 -1 0\n");
  write_file(dir / "t.nhdr", "NRRD0004\ntype: short\ndimension: 3\nsizes: 3 2 1\nencoding: text\n"
                             "line skip: 1\ndata file: t.txt\n");
  expect_values(open_volume((dir / "t.nhdr").string())->read(), std::vector<int16_t>{-5, 4, -3, 2, -1, 0});
}

struct Spelling {
  const char* name;
  ScalarType type;
};

// gtest names the parameter by this (not by its bytes, which hold pointers).
[[maybe_unused]] void PrintTo(const Spelling& s, std::ostream* os) { *os << s.name; }

class NrrdTypeSpelling : public ::testing::TestWithParam<Spelling> {};

TEST_P(NrrdTypeSpelling, ReadsAsItsScalarType) {
  const Spelling s = GetParam();
  TempDir dir;
  // Values 1..8, written in the type's own width.
  std::string data;
  auto put = [&](auto t) {
    using T = decltype(t);
    data = le_bytes(ramp<T>(8, 1, 1));
  };
  switch (s.type) {
    case ScalarType::UInt8: put(uint8_t{}); break;
    case ScalarType::Int8: put(int8_t{}); break;
    case ScalarType::UInt16: put(uint16_t{}); break;
    case ScalarType::Int16: put(int16_t{}); break;
    case ScalarType::UInt32: put(uint32_t{}); break;
    case ScalarType::Int32: put(int32_t{}); break;
    case ScalarType::Float32: put(float{}); break;
    case ScalarType::Float64: put(double{}); break;
  }
  write_file(dir / "x.nrrd", std::string("NRRD0004\ntype: ") + s.name +
                                 "\ndimension: 3\nsizes: 2 2 2\nendian: little\nencoding: raw\n\n" + data);
  auto src = open_volume((dir / "x.nrrd").string());
  EXPECT_EQ(src->info().type, s.type) << s.name;
  expect_values(src->read(), ramp<double>(8, 1, 1));
}

INSTANTIATE_TEST_SUITE_P(
    AllSpellings, NrrdTypeSpelling,
    ::testing::Values(
        Spelling{"uchar", ScalarType::UInt8}, Spelling{"unsigned char", ScalarType::UInt8},
        Spelling{"uint8", ScalarType::UInt8}, Spelling{"uint8_t", ScalarType::UInt8},
        Spelling{"signed char", ScalarType::Int8}, Spelling{"int8", ScalarType::Int8},
        Spelling{"int8_t", ScalarType::Int8}, Spelling{"short", ScalarType::Int16},
        Spelling{"short int", ScalarType::Int16}, Spelling{"signed short", ScalarType::Int16},
        Spelling{"signed short int", ScalarType::Int16}, Spelling{"int16", ScalarType::Int16},
        Spelling{"int16_t", ScalarType::Int16}, Spelling{"ushort", ScalarType::UInt16},
        Spelling{"unsigned short", ScalarType::UInt16}, Spelling{"unsigned short int", ScalarType::UInt16},
        Spelling{"uint16", ScalarType::UInt16}, Spelling{"uint16_t", ScalarType::UInt16},
        Spelling{"int", ScalarType::Int32}, Spelling{"signed int", ScalarType::Int32},
        Spelling{"int32", ScalarType::Int32}, Spelling{"int32_t", ScalarType::Int32},
        Spelling{"uint", ScalarType::UInt32}, Spelling{"unsigned int", ScalarType::UInt32},
        Spelling{"uint32", ScalarType::UInt32}, Spelling{"uint32_t", ScalarType::UInt32},
        Spelling{"float", ScalarType::Float32}, Spelling{"double", ScalarType::Float64}),
    [](const ::testing::TestParamInfo<Spelling>& p) {
      std::string n;
      for (const char* c = p.param.name; *c; ++c) n += (*c == ' ') ? '_' : *c;
      return n;
    });

TEST(NrrdReader, DiagonalSpaceDirectionsAndSpaceOriginGiveSpacingAndOrigin) {
  TempDir dir;
  write_file(dir / "s.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nspace: right-anterior-superior\n"
                             "sizes: 2 3 4\nspace directions: (0.5,0,0) (0,1.25,0) (0,0,3)\n"
                             "space origin: (-10,20.5,3)\nencoding: raw\n\n" +
                                 le_bytes(ramp<uint8_t>(24)));
  auto src = open_volume((dir / "s.nrrd").string());
  EXPECT_EQ(src->info().grid.spacing, (Vec3d{0.5, 1.25, 3}));
  EXPECT_EQ(src->info().grid.origin, (Vec3d{-10, 20.5, 3}));
  expect_values(src->read(), ramp<uint8_t>(24));
}

TEST(NrrdReader, NegativeDirectionFlipsTheAxisAndKeepsWorldPositions) {
  TempDir dir;
  // File sample (fi, fj, fk) has value fi + 10 fj + 100 fk and sits at world
  // origin + fi·d0 + fj·d1 + fk·d2 with d0 = (-2,0,0), d1 = (0,1,0), d2 = (0,0,-0.5).
  const int nx = 3, ny = 2, nz = 4;
  std::vector<int16_t> file;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) file.push_back(static_cast<int16_t>(i + 10 * j + 100 * k));
  write_file(dir / "f.nrrd", "NRRD0004\ntype: short\ndimension: 3\nspace: 3D-right-handed\nsizes: 3 2 4\n"
                             "space directions: (-2,0,0) (0,1,0) (0,0,-0.5)\nspace origin: (10,5,1)\n"
                             "endian: little\nencoding: raw\n\n" +
                                 le_bytes(file));
  auto src = open_volume((dir / "f.nrrd").string());
  const auto& g = src->info().grid;
  EXPECT_EQ(g.spacing, (Vec3d{2, 1, 0.5}));
  Volume v = src->read();
  for (int fk = 0; fk < nz; ++fk)
    for (int fj = 0; fj < ny; ++fj)
      for (int fi = 0; fi < nx; ++fi) {
        Vec3d world{10.0 - 2.0 * fi, 5.0 + fj, 1.0 - 0.5 * fk};
        // Our voxel at that world position, from the grid's own origin and spacing.
        Vec3d idx = (world - g.origin) / g.spacing;
        int64_t i = std::lround(idx.x), j = std::lround(idx.y), k = std::lround(idx.z);
        ASSERT_NEAR(idx.x, static_cast<double>(i), 1e-9);
        ASSERT_NEAR(idx.z, static_cast<double>(k), 1e-9);
        // Reversed order on the flipped axes.
        EXPECT_EQ(i, nx - 1 - fi);
        EXPECT_EQ(j, fj);
        EXPECT_EQ(k, nz - 1 - fk);
        EXPECT_EQ(v.value(i, j, k), fi + 10 * fj + 100 * fk) << fi << "," << fj << "," << fk;
      }
  EXPECT_EQ(g.origin, (Vec3d{6, 5, -0.5}));
}

TEST(NrrdReader, AxisMinsAndMaxsGiveSpacingAndOrigin) {
  TempDir dir;
  write_file(dir / "m.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 5 3 2\n"
                             "axis mins: -1 10 0\naxis maxs: 1 11 4\nencoding: raw\n\n" +
                                 le_bytes(ramp<uint8_t>(30)));
  auto src = open_volume((dir / "m.nrrd").string());
  // Node-centred samples: spacing = (max − min) / (n − 1).
  EXPECT_DOUBLE_EQ(src->info().grid.spacing.x, 0.5);
  EXPECT_DOUBLE_EQ(src->info().grid.spacing.y, 0.5);
  EXPECT_DOUBLE_EQ(src->info().grid.spacing.z, 4.0);
  EXPECT_EQ(src->info().grid.origin, (Vec3d{-1, 10, 0}));
  expect_values(src->read(), ramp<uint8_t>(30));
}

TEST(NrrdReader, AxisMinAboveAxisMaxFlipsTheAxisAndKeepsWorldPositions) {
  TempDir dir;
  // On x, sample 0 is at 4 and sample 4 at 0: positions 4, 3, 2, 1, 0.
  write_file(dir / "r.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 5 1 1\n"
                             "axis mins: 4 0 0\naxis maxs: 0 1 1\nencoding: raw\n\n" +
                                 le_bytes(std::vector<uint8_t>{40, 30, 20, 10, 0}));
  auto src = open_volume((dir / "r.nrrd").string());
  const auto& g = src->info().grid;
  EXPECT_DOUBLE_EQ(g.spacing.x, 1.0);
  EXPECT_DOUBLE_EQ(g.origin.x, 0.0);
  Volume v = src->read();
  // The value of each sample is ten times its world x: check it at every voxel's position.
  for (int64_t i = 0; i < 5; ++i) EXPECT_EQ(v.value(i, 0, 0), 10 * (g.origin.x + static_cast<double>(i) * g.spacing.x)) << i;
}

TEST(NrrdReader, AbsoluteDataFilePathIsUsedAsIs) {
  TempDir dir, other;
  write_file(other / "abs.raw", std::string("\x01\x02\x03\x04", 4));
  write_file(dir / "a.nhdr", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 1 2 2\nencoding: raw\n"
                             "data file: " + (other / "abs.raw").string() + "\n");
  expect_values(open_volume((dir / "a.nhdr").string())->read(), std::vector<uint8_t>{1, 2, 3, 4});
}

TEST(NrrdReader, HeaderWithCrlfLineEndsAndKeyValuePairsIsRead) {
  TempDir dir;
  write_file(dir / "w.nhdr", "NRRD0004\r\ntype: uchar\r\nmy key:=some value\r\ndimension: 3\r\n"
                             "sizes: 2 1 1\r\nencoding: raw\r\ndata file: w.raw\r\n");
  write_file(dir / "w.raw", std::string("\x09\x08", 2));
  expect_values(open_volume((dir / "w.nhdr").string())->read(), std::vector<uint8_t>{9, 8});
}

}  // namespace
