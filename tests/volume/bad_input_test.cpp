// Every class of bad volume input fails with a scrim::Error whose message names the problem (the text is asserted), and non-finite voxels are counted, replaced and left out of the range.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "scrim/base/error.hpp"
#include "scrim/volume/scalar_type.hpp"
#include "scrim/volume/volume_source.hpp"
#include "test_support.hpp"
#include "volume_test_helpers.hpp"

namespace {

using scrim::Vec3i;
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

// Opening and reading the whole volume at `spec`.
std::string open_and_read_error(const std::string& spec, const RawOptions& o = {}) {
  return error_of([&] { (void)open_volume(spec, o)->read(); });
}

RawOptions raw_options(Vec3i dims, ScalarType type) {
  RawOptions o;
  o.dims = dims;
  o.type = type;
  return o;
}

// Bytes that do not compress well, so that a cut gzip really loses data.
std::string noise(std::size_t n) {
  std::string s(n, '\0');
  uint32_t x = 12345;
  for (char& c : s) {
    x = x * 1664525u + 1013904223u;
    c = static_cast<char>(x >> 24);
  }
  return s;
}

const char* kNrrdHead = "NRRD0004\n";

// ---------------------------------------------------------------------------------------------
// Raw files.

TEST(BadRaw, TruncatedFileSaysWhatItHoldsAndWhatIsNeeded) {
  TempDir dir;
  write_file(dir / "short.raw", std::string(1000, '\1'));
  std::string m = open_and_read_error((dir / "short.raw").string(), raw_options({66, 66, 66}, ScalarType::UInt8));
  EXPECT_PRED_FORMAT2(HasText, m, "holds 1000 bytes");
  EXPECT_PRED_FORMAT2(HasText, m, "needs 287496");
  EXPECT_PRED_FORMAT2(HasText, m, "truncated");
  EXPECT_PRED_FORMAT2(HasText, m, "short.raw");
}

TEST(BadNrrd, AsciiValueOutsideTheTypeIsRefused) {
  TempDir dir;
  write_file(dir / "o.nrrd", std::string(kNrrdHead) + "type: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: ascii\n\n"
                                                     "1 2 3 300 5 6 7 8\n");
  std::string m = open_and_read_error((dir / "o.nrrd").string(), {});
  EXPECT_PRED_FORMAT2(HasText, m, "ascii value 300");
  EXPECT_PRED_FORMAT2(HasText, m, "does not fit");
  EXPECT_PRED_FORMAT2(HasText, m, "uint8");
}

TEST(BadRaw, OversizedFileSaysItIsLargerThanTheSizesSay) {
  TempDir dir;
  write_file(dir / "big.raw", std::string(287496 + 512, '\1'));
  std::string m = open_and_read_error((dir / "big.raw").string(), raw_options({66, 66, 66}, ScalarType::UInt8));
  EXPECT_PRED_FORMAT2(HasText, m, "holds 288008 bytes");
  EXPECT_PRED_FORMAT2(HasText, m, "needs 287496");
  EXPECT_PRED_FORMAT2(HasText, m, "larger than");
}

TEST(BadRaw, WrongTypeWidthIsCaughtBySize) {
  TempDir dir;
  write_file(dir / "w.raw", std::string(64, '\0'));  // 4×4×4 uint8, read as int16
  std::string m = open_and_read_error((dir / "w.raw").string(), raw_options({4, 4, 4}, ScalarType::Int16));
  EXPECT_PRED_FORMAT2(HasText, m, "holds 64 bytes");
  EXPECT_PRED_FORMAT2(HasText, m, "needs 128");
}

TEST(BadRaw, ZeroOrNegativeDimsAreRejected) {
  TempDir dir;
  write_file(dir / "v.raw", std::string(16, '\0'));
  for (Vec3i dims : {Vec3i{0, 4, 4}, Vec3i{4, -4, 1}, Vec3i{4, 4, 0}}) {
    std::string m = open_and_read_error((dir / "v.raw").string(), raw_options(dims, ScalarType::UInt8));
    EXPECT_PRED_FORMAT2(HasText, m, "zero or negative");
  }
}

TEST(BadRaw, MissingDimsOrTypeAsksForThem) {
  TempDir dir;
  write_file(dir / "v.raw", std::string(16, '\0'));
  std::string m = open_and_read_error((dir / "v.raw").string());
  EXPECT_PRED_FORMAT2(HasText, m, "has no header");
  EXPECT_PRED_FORMAT2(HasText, m, "--dims");
  RawOptions only_dims;
  only_dims.dims = Vec3i{2, 2, 4};
  EXPECT_PRED_FORMAT2(HasText, open_and_read_error((dir / "v.raw").string(), only_dims), "--type");
}

TEST(BadRaw, UnknownTypeNameListsTheAcceptedOnes) {
  // The raw reader's --type goes through scalar_type_from.
  std::string m = error_of([] { scrim::volume::scalar_type_from("complex", "--type"); });
  EXPECT_PRED_FORMAT2(HasText, m, "--type");
  EXPECT_PRED_FORMAT2(HasText, m, "unknown voxel type 'complex'");
  EXPECT_PRED_FORMAT2(HasText, m, "float32");
  EXPECT_FALSE(scrim::volume::parse_scalar_type("complex").has_value());
  std::string wide = error_of([] { scrim::volume::scalar_type_from("int64", "--type"); });
  EXPECT_PRED_FORMAT2(HasText, wide, "64-bit integer");
}

TEST(BadRaw, BadEndianAndNegativeHeaderSkipAreRejected) {
  TempDir dir;
  write_file(dir / "v.raw", std::string(8, '\0'));
  RawOptions o = raw_options({2, 2, 2}, ScalarType::UInt8);
  o.endian = "middle";
  EXPECT_PRED_FORMAT2(HasText, open_and_read_error((dir / "v.raw").string(), o), "little or big");
  o.endian = "little";
  o.header_skip = -3;
  EXPECT_PRED_FORMAT2(HasText, open_and_read_error((dir / "v.raw").string(), o), "must not be negative");
}

TEST(BadRaw, NonexistentPathAndDirectoryAndUnknownExtension) {
  TempDir dir;
  std::string m = open_and_read_error((dir / "nothere.raw").string(), raw_options({2, 2, 2}, ScalarType::UInt8));
  EXPECT_PRED_FORMAT2(HasText, m, "does not exist");
  EXPECT_PRED_FORMAT2(HasText, m, "nothere.raw");
  EXPECT_PRED_FORMAT2(HasText, open_and_read_error((dir / "nothere.nhdr").string()), "does not exist");
  EXPECT_PRED_FORMAT2(HasText, open_and_read_error(dir.path().string()), "is a directory");
  write_file(dir / "v.xyz", std::string(8, '\0'));
  EXPECT_PRED_FORMAT2(HasText, open_and_read_error((dir / "v.xyz").string()), "unknown file type");
}

TEST(BadGzip, TruncatedGzipSaysTruncated) {
  TempDir dir;
  std::string z = gzip_bytes(noise(4096));
  write_file(dir / "cut.raw.gz", z.substr(0, z.size() / 2));
  std::string m = open_and_read_error((dir / "cut.raw.gz").string(), raw_options({16, 16, 16}, ScalarType::UInt8));
  EXPECT_PRED_FORMAT2(HasText, m, "truncated");
  EXPECT_PRED_FORMAT2(HasText, m, "cut.raw.gz");
  // Only the trailer (CRC and length) missing: still an error.
  write_file(dir / "trailer.raw.gz", z.substr(0, z.size() - 4));
  EXPECT_PRED_FORMAT2(HasText,
                      open_and_read_error((dir / "trailer.raw.gz").string(),
                                          raw_options({16, 16, 16}, ScalarType::UInt8)),
                      "truncated");
}

TEST(BadGzip, CompleteStreamWithTooFewOrTooManyBytesGivesSizes) {
  TempDir dir;
  write_file(dir / "few.raw.gz", gzip_bytes(noise(1000)));
  std::string m = open_and_read_error((dir / "few.raw.gz").string(), raw_options({66, 66, 66}, ScalarType::UInt8));
  EXPECT_PRED_FORMAT2(HasText, m, "holds 1000 bytes");
  EXPECT_PRED_FORMAT2(HasText, m, "needs 287496");
  write_file(dir / "many.raw.gz", gzip_bytes(noise(5000)));
  std::string m2 = open_and_read_error((dir / "many.raw.gz").string(), raw_options({16, 16, 16}, ScalarType::UInt8));
  EXPECT_PRED_FORMAT2(HasText, m2, "decompresses to more than the 4096 bytes");
}

TEST(BadGzip, GarbageIsCorruptGzip) {
  TempDir dir;
  write_file(dir / "junk.raw.gz", noise(5000));
  std::string m = open_and_read_error((dir / "junk.raw.gz").string(), raw_options({16, 16, 16}, ScalarType::UInt8));
  EXPECT_PRED_FORMAT2(HasText, m, "corrupt gzip");
}

TEST(BadGzip, TruncatedGzipInNrrd) {
  TempDir dir;
  std::string z = gzip_bytes(noise(4096));
  write_file(dir / "g.nrrd", std::string(kNrrdHead) +
                                 "type: uchar\ndimension: 3\nsizes: 16 16 16\nencoding: gzip\n\n" +
                                 z.substr(0, z.size() / 3));
  EXPECT_PRED_FORMAT2(HasText, open_and_read_error((dir / "g.nrrd").string()), "truncated");
}

// ---------------------------------------------------------------------------------------------
// NRRD headers.

// Writes header `text` (after the magic line) to dir/name with a 2×2×2 uchar data file.
std::string nhdr(const TempDir& dir, const std::string& text, const std::string& name = "file.nhdr") {
  write_file(dir / "d.raw", std::string(8, '\0'));
  write_file(dir / name, kNrrdHead + text);
  return (dir / name).string();
}

TEST(BadNrrd, ZeroOrNegativeSizesNameTheLine) {
  TempDir dir;
  for (const char* sizes : {"0 2 2", "2 -2 2", "2 2 1.5"}) {
    std::string m = open_and_read_error(
        nhdr(dir, std::string("type: uchar\ndimension: 3\nsizes: ") + sizes + "\nencoding: raw\ndata file: d.raw\n"));
    EXPECT_PRED_FORMAT2(HasText, m, "file.nhdr:4:");
    EXPECT_PRED_FORMAT2(HasText, m, "whole number");
  }
  std::string two = open_and_read_error(nhdr(dir, "type: uchar\ndimension: 3\nsizes: 2 2\nencoding: raw\n"
                                                   "data file: d.raw\n"));
  EXPECT_PRED_FORMAT2(HasText, two, "must give 3 sizes");
}

TEST(BadNrrd, UnknownTypeNamesTheLineAndTheType) {
  TempDir dir;
  std::string m = open_and_read_error(nhdr(dir, "dimension: 3\ntype: quaternion\nsizes: 2 2 2\nencoding: raw\n"
                                                "data file: d.raw\n"));
  EXPECT_PRED_FORMAT2(HasText, m, "file.nhdr:3:");
  EXPECT_PRED_FORMAT2(HasText, m, "unknown voxel type 'quaternion'");
  std::string ll = open_and_read_error(nhdr(dir, "dimension: 3\ntype: long long\nsizes: 2 2 2\nencoding: raw\n"
                                                 "data file: d.raw\n"));
  EXPECT_PRED_FORMAT2(HasText, ll, "64-bit integer");
  std::string block = open_and_read_error(nhdr(dir, "dimension: 3\ntype: block\nsizes: 2 2 2\nencoding: raw\n"
                                                    "data file: d.raw\n"));
  EXPECT_PRED_FORMAT2(HasText, block, "block");
}

TEST(BadNrrd, MalformedLineGivesFileAndLineNumber) {
  TempDir dir;
  std::string m = open_and_read_error(nhdr(dir, "type: uchar\n# a comment\nthis line has no colon\n"
                                                "dimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: d.raw\n"));
  EXPECT_PRED_FORMAT2(HasText, m, "file.nhdr:4:");
  EXPECT_PRED_FORMAT2(HasText, m, "'this line has no colon' is not a NRRD field");
}

TEST(BadNrrd, UnknownFieldIsNamed) {
  TempDir dir;
  std::string m = open_and_read_error(nhdr(dir, "type: uchar\ndimension: 3\nsizes: 2 2 2\nfrobnicate: 7\n"
                                                "encoding: raw\ndata file: d.raw\n"));
  EXPECT_PRED_FORMAT2(HasText, m, "file.nhdr:5:");
  EXPECT_PRED_FORMAT2(HasText, m, "unknown NRRD field 'frobnicate'");
}

TEST(BadNrrd, NotANumberIsNamed) {
  TempDir dir;
  std::string m = open_and_read_error(nhdr(dir, "type: uchar\ndimension: 3\nsizes: 2 two 2\nencoding: raw\n"
                                                "data file: d.raw\n"));
  EXPECT_PRED_FORMAT2(HasText, m, "file.nhdr:4:");
  EXPECT_PRED_FORMAT2(HasText, m, "'two' is not a number");
}

TEST(BadNrrd, MissingMagicIsNotNrrd) {
  TempDir dir;
  write_file(dir / "x.nhdr", "type: uchar\ndimension: 3\n");
  EXPECT_PRED_FORMAT2(HasText, open_and_read_error((dir / "x.nhdr").string()), "not a NRRD file");
}

TEST(BadNrrd, MissingDataFileIsNamed) {
  TempDir dir;
  write_file(dir / "m.nhdr", std::string(kNrrdHead) +
                                 "type: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: gone.raw\n");
  std::string m = open_and_read_error((dir / "m.nhdr").string());
  EXPECT_PRED_FORMAT2(HasText, m, "gone.raw");
  EXPECT_PRED_FORMAT2(HasText, m, "does not exist");
  // One missing slice of a printf list.
  write_file(dir / "s.1", std::string(4, '\0'));
  write_file(dir / "s.nhdr", std::string(kNrrdHead) +
                                 "type: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: s.%d 1 2 1\n");
  std::string s = open_and_read_error((dir / "s.nhdr").string());
  EXPECT_PRED_FORMAT2(HasText, s, "s.2");
  EXPECT_PRED_FORMAT2(HasText, s, "does not exist");
}

TEST(BadNrrd, WrongDataFileSizeGivesSizes) {
  TempDir dir;
  write_file(dir / "d5.raw", std::string(5, '\0'));
  write_file(dir / "w.nhdr", std::string(kNrrdHead) +
                                 "type: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: d5.raw\n");
  std::string m = open_and_read_error((dir / "w.nhdr").string());
  EXPECT_PRED_FORMAT2(HasText, m, "holds 5 bytes");
  EXPECT_PRED_FORMAT2(HasText, m, "needs 8");
}

struct Missing {
  const char* field;
  const char* header;
};

// gtest names the parameter by this (not by its bytes, which hold pointers).
[[maybe_unused]] void PrintTo(const Missing& m, std::ostream* os) { *os << m.field; }

class BadNrrdMissingField : public ::testing::TestWithParam<Missing> {};

TEST_P(BadNrrdMissingField, SaysWhichFieldIsMissing) {
  TempDir dir;
  std::string m = open_and_read_error(nhdr(dir, GetParam().header));
  EXPECT_PRED_FORMAT2(HasText, m, std::string("header has no '") + GetParam().field + ":' field");
}

INSTANTIATE_TEST_SUITE_P(
    RequiredFields, BadNrrdMissingField,
    ::testing::Values(Missing{"type", "dimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: d.raw\n"},
                      Missing{"sizes", "type: uchar\ndimension: 3\nencoding: raw\ndata file: d.raw\n"},
                      Missing{"encoding", "type: uchar\ndimension: 3\nsizes: 2 2 2\ndata file: d.raw\n"},
                      Missing{"dimension", "type: uchar\nsizes: 2 2 2\nencoding: raw\ndata file: d.raw\n"},
                      Missing{"endian", "type: short\ndimension: 3\nsizes: 2 2 1\nencoding: raw\n"
                                        "data file: d.raw\n"}),
    [](const ::testing::TestParamInfo<Missing>& p) { return std::string(p.param.field); });

TEST(BadNrrd, Bzip2EncodingIsNamedWithTheFix) {
  TempDir dir;
  std::string m = open_and_read_error(nhdr(dir, "type: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: bzip2\n"
                                                "data file: d.raw\n"));
  EXPECT_PRED_FORMAT2(HasText, m, "bzip2");
  EXPECT_PRED_FORMAT2(HasText, m, "gzip");
  std::string hex = open_and_read_error(nhdr(dir, "type: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: hex\n"
                                                  "data file: d.raw\n"));
  EXPECT_PRED_FORMAT2(HasText, hex, "encoding 'hex' is not supported");
}

TEST(BadNrrd, ObliqueSpaceDirectionsAreNotAxisAligned) {
  TempDir dir;
  std::string m = open_and_read_error(nhdr(dir, "type: uchar\ndimension: 3\nsizes: 2 2 2\n"
                                                "space directions: (0.7,0.7,0) (-0.7,0.7,0) (0,0,1)\n"
                                                "encoding: raw\ndata file: d.raw\n"));
  EXPECT_PRED_FORMAT2(HasText, m, "not axis-aligned");
  // A permutation is not axis-aligned in scrim's sense either.
  std::string p = open_and_read_error(nhdr(dir, "type: uchar\ndimension: 3\nsizes: 2 2 2\n"
                                                "space directions: (0,1,0) (1,0,0) (0,0,1)\n"
                                                "encoding: raw\ndata file: d.raw\n"));
  EXPECT_PRED_FORMAT2(HasText, p, "not axis-aligned");
}

TEST(BadNrrd, FourDimensionalDataIsRefused) {
  TempDir dir;
  std::string m = open_and_read_error(nhdr(dir, "type: uchar\ndimension: 4\nsizes: 3 2 2 2\nencoding: raw\n"
                                                "data file: d.raw\n"));
  EXPECT_PRED_FORMAT2(HasText, m, "file.nhdr:3:");
  EXPECT_PRED_FORMAT2(HasText, m, "4-D data is not supported");
}

TEST(BadNrrd, ByteSkipMinusOneNeedsRawEncoding) {
  TempDir dir;
  std::string m = open_and_read_error(nhdr(dir, "type: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: gzip\n"
                                                "byte skip: -1\ndata file: d.raw\n"));
  EXPECT_PRED_FORMAT2(HasText, m, "'byte skip: -1' works only with raw");
}

TEST(BadNrrd, DataFileCountThatCannotHoldTheSizes) {
  TempDir dir;
  for (int i = 1; i <= 3; ++i) write_file(dir / ("q." + std::to_string(i)), std::string(4, '\0'));
  write_file(dir / "q.nhdr", std::string(kNrrdHead) +
                                 "type: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: q.%d 1 3 1\n");
  EXPECT_PRED_FORMAT2(HasText, open_and_read_error((dir / "q.nhdr").string()), "expected 2 files");
  write_file(dir / "n.nhdr", std::string(kNrrdHead) +
                                 "type: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: q.%d 1 3 -1\n");
  EXPECT_PRED_FORMAT2(HasText, open_and_read_error((dir / "n.nhdr").string()), "never goes from 1 to 3");
  write_file(dir / "l.nhdr", std::string(kNrrdHead) +
                                 "type: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: LIST\n");
  EXPECT_PRED_FORMAT2(HasText, open_and_read_error((dir / "l.nhdr").string()), "followed by no file names");
}

TEST(BadNrrd, LineSkipPastTheEndAndTooFewAsciiValues) {
  TempDir dir;
  write_file(dir / "t.txt", "1 2 3\n");
  write_file(dir / "a.nhdr", std::string(kNrrdHead) +
                                 "type: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: ascii\ndata file: t.txt\n");
  std::string m = open_and_read_error((dir / "a.nhdr").string());
  EXPECT_PRED_FORMAT2(HasText, m, "holds 3 ascii values");
  EXPECT_PRED_FORMAT2(HasText, m, "needs 8");
  write_file(dir / "s.nhdr", std::string(kNrrdHead) +
                                 "type: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: ascii\nline skip: 5\n"
                                 "data file: t.txt\n");
  EXPECT_PRED_FORMAT2(HasText, open_and_read_error((dir / "s.nhdr").string()), "skips past the end");
}

TEST(BadNrrd, ZeroSpacingZeroDirectionAndBadEndianAreNamed) {
  TempDir dir;
  std::string spacing = open_and_read_error(nhdr(dir, "type: uchar\ndimension: 3\nsizes: 2 2 2\n"
                                                      "spacings: 1 0 1\nencoding: raw\ndata file: d.raw\n"));
  EXPECT_PRED_FORMAT2(HasText, spacing, "spacing");
  EXPECT_PRED_FORMAT2(HasText, spacing, "must be positive");
  std::string zero = open_and_read_error(nhdr(dir, "type: uchar\ndimension: 3\nsizes: 2 2 2\n"
                                                   "space directions: (1,0,0) (0,0,0) (0,0,1)\n"
                                                   "encoding: raw\ndata file: d.raw\n"));
  EXPECT_PRED_FORMAT2(HasText, zero, "space direction of axis 1 is zero");
  std::string endian = open_and_read_error(nhdr(dir, "type: uchar\ndimension: 3\nsizes: 2 2 2\n"
                                                     "endian: middle\nencoding: raw\ndata file: d.raw\n"));
  EXPECT_PRED_FORMAT2(HasText, endian, "file.nhdr:5:");
  EXPECT_PRED_FORMAT2(HasText, endian, "must be little or big");
}

TEST(BadRaw, ZeroOrNegativeSpacingIsRejected) {
  TempDir dir;
  write_file(dir / "v.raw", std::string(8, '\0'));
  RawOptions o = raw_options({2, 2, 2}, ScalarType::UInt8);
  o.spacing = {1, -2, 1};
  EXPECT_PRED_FORMAT2(HasText, open_and_read_error((dir / "v.raw").string(), o), "must be positive");
}

// ---------------------------------------------------------------------------------------------
// Too large for memory.

TEST(TooLarge, SyntheticVolumeLargerThanMemorySuggestsMpirun) {
  auto src = open_volume("synthetic:box:100000");
  std::string m = error_of([&] { (void)src->read(); });
  EXPECT_PRED_FORMAT2(HasText, m, "memory");
  EXPECT_PRED_FORMAT2(HasText, m, "mpirun");
  EXPECT_PRED_FORMAT2(HasText, m, "100000×100000×100000");
}

TEST(TooLarge, SparseRawFileLargerThanMemorySuggestsMpirun) {
  TempDir dir;
  const Vec3i dims{16384, 16384, 4096};  // 1 TiB of uint8, stored sparse
  const int64_t size = dims.x * dims.y * dims.z;
  int fd = ::open((dir / "huge.raw").c_str(), O_CREAT | O_WRONLY | O_TRUNC, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::ftruncate(fd, size), 0) << "the temp file system cannot hold a sparse 1 TiB file";
  ::close(fd);
  auto src = open_volume((dir / "huge.raw").string(), raw_options(dims, ScalarType::UInt8));
  std::string m = error_of([&] { (void)src->read(); });
  EXPECT_PRED_FORMAT2(HasText, m, "memory");
  EXPECT_PRED_FORMAT2(HasText, m, "mpirun");
}

TEST(TooLarge, SizesWhoseVoxelCountOverflows64BitsAreRejected) {
  TempDir dir;
  write_file(dir / "d.raw", std::string(8, '\0'));
  std::string nrrd = open_and_read_error(nhdr(dir, "type: uchar\ndimension: 3\n"
                                                   "sizes: 4294967296 4294967296 4294967296\nencoding: raw\n"
                                                   "data file: d.raw\n"));
  EXPECT_PRED_FORMAT2(HasText, nrrd, "too many voxels");
  std::string raw = open_and_read_error((dir / "d.raw").string(),
                                        raw_options({1 << 22, 1 << 22, 1 << 22}, ScalarType::UInt8));
  EXPECT_PRED_FORMAT2(HasText, raw, "too many voxels");
  EXPECT_PRED_FORMAT2(HasText, open_and_read_error("synthetic:box:3000000"), "too many voxels");
}

// ---------------------------------------------------------------------------------------------
// Non-finite voxels.

TEST(NonFinite, ReplaceCountsAndReplacesNanAndInfAndRangeSkipsThem) {
  TempDir dir;
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  std::vector<float> v = {1, nan, 2, -3.5f, inf, 4, nan, 0.5f, -inf, 7, nan, 6};
  std::string bytes;
  for (float f : v) {
    uint32_t u = std::bit_cast<uint32_t>(f);
    for (int b = 0; b < 4; ++b) bytes.push_back(static_cast<char>((u >> (8 * b)) & 0xff));
  }
  write_file(dir / "nan.raw", bytes);
  Volume vol = open_volume((dir / "nan.raw").string(), raw_options({3, 2, 2}, ScalarType::Float32))->read();
  auto r = vol.range();
  EXPECT_EQ(r.lo, -3.5);
  EXPECT_EQ(r.hi, 7);
  EXPECT_EQ(vol.replace_non_finite(-1), 5);
  for (std::size_t i = 0; i < v.size(); ++i) {
    int64_t x = static_cast<int64_t>(i % 3), y = static_cast<int64_t>(i / 3 % 2), z = static_cast<int64_t>(i / 6);
    double expected = std::isfinite(v[i]) ? v[i] : -1.0;
    EXPECT_EQ(vol.value(x, y, z), expected) << i;
  }
  EXPECT_EQ(vol.replace_non_finite(-1), 0);
  auto after = vol.range();
  EXPECT_EQ(after.lo, -3.5);
  EXPECT_EQ(after.hi, 7);
}

TEST(NonFinite, DoubleVolumeAndIntegerVolume) {
  TempDir dir;
  std::vector<double> v = {std::nan(""), 2, -std::numeric_limits<double>::infinity(), 8};
  std::string bytes;
  for (double d : v) {
    uint64_t u = std::bit_cast<uint64_t>(d);
    for (int b = 0; b < 8; ++b) bytes.push_back(static_cast<char>((u >> (8 * b)) & 0xff));
  }
  write_file(dir / "d.raw", bytes);
  Volume vol = open_volume((dir / "d.raw").string(), raw_options({2, 2, 1}, ScalarType::Float64))->read();
  EXPECT_EQ(vol.range().lo, 2);
  EXPECT_EQ(vol.range().hi, 8);
  EXPECT_EQ(vol.replace_non_finite(0), 2);
  EXPECT_EQ(vol.value(0, 0, 0), 0);
  EXPECT_EQ(vol.value(0, 1, 0), 0);
  // All non-finite: range {0, 0}.
  std::string all_nan;
  for (int i = 0; i < 4; ++i) {
    uint64_t u = std::bit_cast<uint64_t>(std::nan(""));
    for (int b = 0; b < 8; ++b) all_nan.push_back(static_cast<char>((u >> (8 * b)) & 0xff));
  }
  write_file(dir / "n.raw", all_nan);
  Volume none = open_volume((dir / "n.raw").string(), raw_options({2, 2, 1}, ScalarType::Float64))->read();
  EXPECT_EQ(none.range().lo, 0);
  EXPECT_EQ(none.range().hi, 0);
  // Integers have no non-finite values.
  write_file(dir / "i.raw", std::string("\x05\xff\x00\x80", 4));
  Volume ints = open_volume((dir / "i.raw").string(), raw_options({4, 1, 1}, ScalarType::Int8))->read();
  EXPECT_EQ(ints.replace_non_finite(0), 0);
  EXPECT_EQ(ints.range().lo, -128);
  EXPECT_EQ(ints.range().hi, 5);
}

}  // namespace
