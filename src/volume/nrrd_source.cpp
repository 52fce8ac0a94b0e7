// NRRD reader (teem.sourceforge.net/nrrd/format.html): attached (.nrrd) and detached (.nhdr)
// headers; raw, gzip and ascii encodings; every type spelling; sizes, spacings, axis mins/maxs,
// axis-aligned space directions (negative ones flip the axis on read) and space origin; line
// skip and byte skip; "data file:" as one file, as LIST, and in the printf form
// "quarter.%d 1 93 1 [subdim]".
//
// Line skip is applied to the file as stored and byte skip to the decoded bytes, as teem does.
#include <array>
#include <cerrno>
#include <cstring>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>

#include "data_layout.hpp"
#include "mirrored_region.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/volume/volume_source.hpp"
#include "volume_sources.hpp"

namespace scrim::volume {

namespace fs = std::filesystem;

namespace {

// A header line for a message: control bytes (a NUL would end the message) as '?'.
std::string printable(std::string text) {
  if (text.size() > 60) text = text.substr(0, 57) + "...";
  for (char& c : text)
    if (static_cast<unsigned char>(c) < 32) c = '?';
  return text;
}

// More data files than this (one per slice at most) is a header error, not a volume.
constexpr long long kMaxDataFiles = 1 << 20;

struct Header {
  Grid grid;
  DataLayout layout;
  AxisFlips flip{false, false, false};
};

class HeaderParser {
 public:
  explicit HeaderParser(const fs::path& path) : path_(path), name_(path.string()) {}

  Header parse();

 private:
  void check_magic(std::ifstream& in) const;
  // Each reads one group of header fields; false when `field` is not of its group.
  bool shape_field(int line_no, const std::string& field, const std::string& value);
  bool geometry_field(int line_no, const std::string& field, const std::string& value);
  bool storage_field(int line, const std::string& field, const std::string& value, std::ifstream& in, int& line_no);
  static bool descriptive_field(const std::string& field);
  void check_kinds() const;
  void layout(std::ifstream& in);
  void geometry();
  [[noreturn]] void fail(int line, const std::string& why) const {
    throw Error(cat(name_, ":", line, ": ", why));
  }
  std::vector<double> numbers(int line, const std::string& field, const std::string& text,
                              bool allow_nan) const;
  Vec3d vector(int line, const std::string& text) const;
  void data_file(int line, const std::string& value, std::ifstream& in, int& line_no);

  fs::path path_;
  std::string name_;
  Header h_;
  long long dimension_ = 0;
  std::optional<Vec3i> sizes_;
  std::optional<std::vector<double>> spacings_, axis_mins_, axis_maxs_;
  std::optional<std::array<Vec3d, 3>> directions_;
  std::optional<Vec3d> space_origin_;
  std::optional<ScalarType> type_;
  std::string encoding_ = "", endian_ = "";
  std::vector<std::string> data_files_;
  long long subdim_ = -1;
  bool have_data_file_ = false;
  std::vector<std::string> kinds_;
  int kinds_line_ = 0;
};

std::vector<double> HeaderParser::numbers(int line, const std::string& field,
                                          const std::string& text, bool allow_nan) const {
  std::vector<double> v;
  for (const std::string& piece : split(text, " \t")) {
    std::string p = to_lower(piece);
    if (allow_nan && p == "nan") {
      v.push_back(NAN);
      continue;
    }
    try {
      v.push_back(parse_double(piece, field));
    } catch (const Error&) {
      fail(line, cat("'", field, ": ", text, "': '", piece, "' is not a number"));
    }
  }
  return v;
}

Vec3d HeaderParser::vector(int line, const std::string& text) const {
  std::string t(trim(text));
  if (t.size() < 2 || t.front() != '(' || t.back() != ')')
    fail(line, cat("expected a vector like (1,0,0), got '", t, "'"));
  std::vector<double> v;
  for (const std::string& piece : split(t.substr(1, t.size() - 2), ", \t"))
    v.push_back(parse_double(piece, cat(name_, ":", line)));
  if (v.size() != 3)
    fail(line, cat("expected 3 components in '", t, "'; scrim reads 3-D space only"));
  return {v[0], v[1], v[2]};
}

void HeaderParser::data_file(int line, const std::string& value, std::ifstream& in, int& line_no) {
  have_data_file_ = true;
  std::vector<std::string> words = split(value, " \t");
  if (words.empty()) fail(line, "'data file:' names no file");
  fs::path dir = path_.parent_path();
  if (to_lower(words[0]) == "list") {
    if (words.size() > 1) subdim_ = parse_integer(words[1], cat(name_, ":", line, ": LIST subdim"));
    // Every remaining line of the header file names one data file.
    std::string name;
    while (std::getline(in, name)) {
      ++line_no;
      std::string_view n = trim(name);
      if (!n.empty()) data_files_.push_back((dir / std::string(n)).string());
    }
    if (data_files_.empty()) fail(line, "'data file: LIST' is followed by no file names");
    return;
  }
  if (words.size() >= 4 && words[0].find('%') != std::string::npos) {
    // printf form: <format> <min> <max> <step> [<subdim>]
    std::regex one_int("^[^%]*%[0-9]*d[^%]*$");
    if (!std::regex_match(words[0], one_int))
      fail(line, cat("'data file: ", value, "': the format must hold one %d (optionally %03d)"));
    long long lo = parse_integer(words[1], cat(name_, ":", line, ": data file min"));
    long long hi = parse_integer(words[2], cat(name_, ":", line, ": data file max"));
    long long step = parse_integer(words[3], cat(name_, ":", line, ": data file step"));
    if (words.size() > 4) subdim_ = parse_integer(words[4], cat(name_, ":", line, ": subdim"));
    // In unsigned 64-bit arithmetic: hi - lo and the steps overflow long long for extreme values.
    if (step == 0 || (step > 0 ? hi < lo : hi > lo))
      fail(line, cat("'data file: ", value, "': step ", step, " never goes from ", lo, " to ", hi));
    const uint64_t distance = step > 0 ? static_cast<uint64_t>(hi) - static_cast<uint64_t>(lo)
                                       : static_cast<uint64_t>(lo) - static_cast<uint64_t>(hi);
    const uint64_t stride = step > 0 ? static_cast<uint64_t>(step) : static_cast<uint64_t>(-(step + 1)) + 1;
    if (distance / stride >= static_cast<uint64_t>(kMaxDataFiles))
      fail(line, cat("'data file: ", value, "' names more than ", kMaxDataFiles,
                     " files, the most scrim reads (one per slice): check min, max and step"));
    const auto count = static_cast<long long>(distance / stride) + 1;
    for (long long n = 0; n < count; ++n) {
      char buf[4096];
      const int written = std::snprintf(buf, sizeof buf, words[0].c_str(), static_cast<int>(lo + n * step));
      if (written < 0 || static_cast<std::size_t>(written) >= sizeof buf)
        fail(line, cat("'data file: ", value, "': the file names it makes are too long"));
      data_files_.push_back((dir / buf).string());
    }
    return;
  }
  if (words.size() != 1 && value.find('%') == std::string::npos) {
    // A single name may contain spaces.
    data_files_.push_back((dir / std::string(trim(value))).string());
    return;
  }
  if (words.size() != 1) fail(line, cat("cannot read 'data file: ", value, "'"));
  data_files_.push_back((dir / words[0]).string());
}

Header HeaderParser::parse() {
  std::ifstream in(path_, std::ios::binary);
  if (!in) throw Error(cat("cannot open '", name_, "': ", std::strerror(errno)));
  check_magic(in);
  std::string line;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find('\0') != std::string::npos)
      fail(line_no, cat("'", printable(line), "' holds a NUL byte: the header is damaged, or binary data begins before "
                        "the blank line that ends it"));
    if (trim(line).empty()) break;  // the blank line that ends an attached header
    if (line[0] == '#') continue;
    if (line.find(":=") != std::string::npos) continue;  // key/value pairs carry no geometry
    auto colon = line.find(": ");
    if (colon == std::string::npos) {
      if (!line.empty() && line.back() == ':') colon = line.size() - 1;
      else fail(line_no, cat("'", line, "' is not a NRRD field (expected 'field: value')"));
    }
    std::string field = to_lower(trim(line.substr(0, colon)));
    std::string value(trim(line.substr(std::min(line.size(), colon + 1))));
    if (!shape_field(line_no, field, value) && !geometry_field(line_no, field, value) &&
        !storage_field(line_no, field, value, in, line_no) && !descriptive_field(field))
      fail(line_no, cat("unknown NRRD field '", field, "'"));
  }

  if (dimension_ == 0) throw Error(cat(name_, ": header has no 'dimension:' field"));
  if (kinds_line_ > 0) check_kinds();
  if (!type_) throw Error(cat(name_, ": header has no 'type:' field"));
  if (!sizes_) throw Error(cat(name_, ": header has no 'sizes:' field"));
  if (encoding_.empty()) throw Error(cat(name_, ": header has no 'encoding:' field"));
  layout(in);
  geometry();
  return h_;
}

void HeaderParser::check_magic(std::ifstream& in) const {
  std::string line;
  if (!std::getline(in, line) || line.rfind("NRRD", 0) != 0)
    throw Error(cat(name_, ": not a NRRD file (its first line must be the magic NRRD0001..NRRD0005)"));
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (!std::regex_match(line, std::regex("NRRD000[1-5]")))
    throw Error(cat(name_, ":1: the magic '", printable(line), "' is not a NRRD version scrim reads; it must be one of "
                    "NRRD0001..NRRD0005"));
}

bool HeaderParser::shape_field(int line_no, const std::string& field, const std::string& value) {
  if (field == "dimension") {
    dimension_ = parse_integer(value, cat(name_, ":", line_no, ": dimension"));
    if (dimension_ != 3)
      fail(line_no, cat(dimension_, "-D data is not supported: scrim renders scalar 3-D volumes",
                        dimension_ == 4 ? " (for 4-D data such as vectors or time series, extract one "
                                          "3-D volume first, e.g. with 'unu slice')"
                                        : ""));
  } else if (field == "type") {
    if (to_lower(value) == "block") fail(line_no, "type 'block' is not supported; use a scalar type");
    type_ = scalar_type_from(value, cat(name_, ":", line_no));
  } else if (field == "sizes") {
    auto v = numbers(line_no, field, value, false);
    if (v.size() != 3) fail(line_no, cat("'sizes: ", value, "' must give 3 sizes for 3-D data"));
    for (double s : v) {
      if (!(s >= 1) || s != std::floor(s))
        fail(line_no, cat("'sizes: ", value, "': every size must be a whole number ≥ 1"));
      if (s > 0x1p62)  // also infinity; the cast below must stay defined
        fail(line_no, cat("'sizes: ", value, "': size ", s, " is too large; check the sizes"));
    }
    sizes_ = Vec3i{static_cast<int64_t>(v[0]), static_cast<int64_t>(v[1]), static_cast<int64_t>(v[2])};
  } else if (field == "kinds") {
    kinds_ = split(value, " \t");
    kinds_line_ = line_no;
  } else if (field == "block size" || field == "blocksize") {
    fail(line_no, "'block size:' (type block) is not supported");
  } else {
    return false;
  }
  return true;
}

bool HeaderParser::geometry_field(int line_no, const std::string& field, const std::string& value) {
  if (field == "spacings") {
    spacings_ = numbers(line_no, field, value, true);
    if (spacings_->size() != 3) fail(line_no, "'spacings:' must give 3 values");
  } else if (field == "axis mins" || field == "axismins") {
    axis_mins_ = numbers(line_no, field, value, true);
  } else if (field == "axis maxs" || field == "axismaxs") {
    axis_maxs_ = numbers(line_no, field, value, true);
  } else if (field == "space directions") {
    std::regex vec("\\([^)]*\\)|none");
    std::vector<Vec3d> d;
    for (auto it = std::sregex_iterator(value.begin(), value.end(), vec); it != std::sregex_iterator(); ++it) {
      if (it->str() == "none") fail(line_no, "'space directions:' has 'none' for a spatial axis");
      d.push_back(vector(line_no, it->str()));
    }
    if (d.size() != 3) fail(line_no, "'space directions:' must give 3 vectors");
    directions_ = std::array<Vec3d, 3>{d[0], d[1], d[2]};
  } else if (field == "space origin") {
    space_origin_ = vector(line_no, value);
  } else {
    return false;
  }
  return true;
}

bool HeaderParser::storage_field(int line, const std::string& field, const std::string& value, std::ifstream& in,
                                 int& line_no) {
  if (field == "encoding") {
    encoding_ = to_lower(value);
  } else if (field == "endian") {
    endian_ = to_lower(value);
    if (endian_ != "little" && endian_ != "big") fail(line, cat("'endian: ", value, "' must be little or big"));
  } else if (field == "data file" || field == "datafile") {
    data_file(line, value, in, line_no);
  } else if (field == "line skip" || field == "lineskip") {
    h_.layout.line_skip = parse_integer(value, cat(name_, ":", line, ": line skip"));
    if (h_.layout.line_skip < 0) fail(line, "'line skip:' must not be negative");
  } else if (field == "byte skip" || field == "byteskip") {
    h_.layout.byte_skip = parse_integer(value, cat(name_, ":", line, ": byte skip"));
    if (h_.layout.byte_skip < -1) fail(line, "'byte skip:' must be -1 or more");
  } else {
    return false;
  }
  return true;
}

// Fields that describe the data but change nothing scrim reads.
bool HeaderParser::descriptive_field(const std::string& field) {
  return field == "content" || field == "min" || field == "max" || field == "old min" || field == "oldmin" ||
         field == "old max" || field == "oldmax" || field == "centers" || field == "centerings" ||
         field == "labels" || field == "units" || field == "space units" || field == "space" ||
         field == "space dimension" || field == "measurement frame" || field == "thicknesses" ||
         field == "number" || field == "sample units" || field == "sampleunits";
}

// Every axis must be a spatial one: '3-vector space space' is a 2-D image of vectors.
void HeaderParser::check_kinds() const {
  if (static_cast<long long>(kinds_.size()) != dimension_)
    fail(kinds_line_, cat("'kinds:' gives ", kinds_.size(), " kinds for ", dimension_, " axes; give one per axis"));
  for (std::size_t a = 0; a < kinds_.size(); ++a) {
    const std::string k = to_lower(kinds_[a]);
    if (k != "domain" && k != "space" && k != "time" && k != "???" && k != "none")
      fail(kinds_line_, cat("axis ", a, " has kind '", kinds_[a], "', not a spatial axis (domain or space): the data is not ",
                            "a scalar 3-D volume; scrim renders scalar volumes (extract one component first, e.g. "
                            "with 'unu slice -a ", a, " -p 0')"));
  }
}

// The data layout: encoding, byte order, and which files hold which voxels. `in` stands after
// the header (an attached header's data starts there).
void HeaderParser::layout(std::ifstream& in) {
  DataLayout& L = h_.layout;
  L.source = name_;
  L.type = *type_;
  L.dims = *sizes_;
  validate(Grid{L.dims, {1, 1, 1}, {0, 0, 0}}, name_);  // before the sizes are multiplied
  if (encoding_ == "raw") L.encoding = Encoding::Raw;
  else if (encoding_ == "gzip" || encoding_ == "gz") L.encoding = Encoding::Gzip;
  else if (encoding_ == "ascii" || encoding_ == "text" || encoding_ == "txt") L.encoding = Encoding::Ascii;
  else if (encoding_ == "bzip2" || encoding_ == "bz2")
    throw Error(cat(name_, ": encoding bzip2 is not supported; recompress the data with gzip ",
                    "(unu save -e gzip) or store it raw"));
  else
    throw Error(cat(name_, ": encoding '", encoding_, "' is not supported; use raw, gzip or ascii"));
  if (L.byte_skip == -1 && L.encoding != Encoding::Raw)
    throw Error(cat(name_, ": 'byte skip: -1' works only with raw encoding"));
  if (endian_.empty() && scalar_size(L.type) > 1 && L.encoding != Encoding::Ascii)
    throw Error(cat(name_, ": header has no 'endian:' field, which ", scalar_name(L.type),
                    " data needs; add 'endian: little' or 'endian: big'"));
  L.endian = endian_ == "big" ? std::endian::big : std::endian::little;

  if (have_data_file_) {
    L.files.assign(data_files_.begin(), data_files_.end());
  } else {
    L.files = {path_};
    L.start_offset = static_cast<int64_t>(in.tellg());
    if (in.tellg() < 0) throw Error(cat(name_, ": attached header is not followed by data"));
  }
  const int64_t total = L.dims.x * L.dims.y * L.dims.z;
  const auto nfiles = static_cast<int64_t>(L.files.size());
  const long long subdim = subdim_ < 0 ? (nfiles > 1 ? 2 : 3) : subdim_;
  if (subdim < 1 || subdim > 3) throw Error(cat(name_, ": data file subdim ", subdim, " must be 1, 2 or 3"));
  L.elements_per_file = subdim == 3 ? total / nfiles : (subdim == 2 ? L.dims.x * L.dims.y : L.dims.x);
  if (L.elements_per_file * nfiles != total)
    throw Error(cat(name_, ": ", nfiles, " data files of ", subdim, "-D slices cannot hold ",
                    L.dims.x, "×", L.dims.y, "×", L.dims.z, " voxels; expected ",
                    total / std::max<int64_t>(L.elements_per_file, 1), " files"));
}

// The grid: spacings from the space directions, else from "spacings:", else from the axis mins
// and maxs; then the origin.
void HeaderParser::geometry() {
  Grid& g = h_.grid;
  g.dims = h_.layout.dims;
  if (directions_) {
    const std::array<Vec3d, 3> directions = *directions_;
    for (int a = 0; a < 3; ++a) {
      const Vec3d d = a == 0 ? directions[0] : (a == 1 ? directions[1] : directions[2]);
      for (int b = 0; b < 3; ++b)
        if (b != a && d[b] != 0)
          throw Error(cat(name_, ": space directions are not axis-aligned (axis ", a, " is (", d,
                          ")); oblique or permuted grids are not supported — resample the data onto ",
                          "an axis-aligned grid first"));
      if (d[a] == 0) throw Error(cat(name_, ": space direction of axis ", a, " is zero"));
      g.spacing[a] = std::fabs(d[a]);
      h_.flip[static_cast<std::size_t>(a)] = d[a] < 0;
    }
  } else if (spacings_) {
    for (int a = 0; a < 3; ++a) {
      double s = (*spacings_)[static_cast<std::size_t>(a)];
      g.spacing[a] = std::isnan(s) ? 1.0 : std::fabs(s);
      h_.flip[static_cast<std::size_t>(a)] = s < 0;
    }
  } else if (axis_mins_ && axis_maxs_ && axis_mins_->size() == 3 && axis_maxs_->size() == 3) {
    for (int a = 0; a < 3; ++a) {
      double lo = (*axis_mins_)[static_cast<std::size_t>(a)], hi = (*axis_maxs_)[static_cast<std::size_t>(a)];
      if (std::isfinite(lo) && std::isfinite(hi) && hi != lo && g.dims[a] > 1) {
        g.spacing[a] = std::fabs(hi - lo) / static_cast<double>(g.dims[a] - 1);
        g.origin[a] = std::min(lo, hi);
        h_.flip[static_cast<std::size_t>(a)] = hi < lo;  // sample 0 at `lo`, the larger end
      }
    }
  }
  if (space_origin_) g.origin = *space_origin_;
  // A flipped axis keeps its world position: our index 0 is the file's last sample on it.
  for (int a = 0; a < 3; ++a)
    if (h_.flip[static_cast<std::size_t>(a)] && (space_origin_ || directions_))
      g.origin[a] -= static_cast<double>(g.dims[a] - 1) * g.spacing[a];
  validate(g, name_);
}

class NrrdSource final : public VolumeSource {
 public:
  NrrdSource(const fs::path& path, Header header) : header_(std::move(header)) {
    info_ = {header_.grid, header_.layout.type, path.string(), "nrrd"};
    check_layout(header_.layout);
  }
  const VolumeInfo& info() const override { return info_; }
  std::vector<fs::path> files() const override {
    std::vector<fs::path> f = header_.layout.files;
    f.push_back(info_.name);
    return f;
  }
  Volume read_region(const Box3i& requested) const override {
    const Grid& g = header_.grid;
    Box3i box = intersect(requested, g.index_box());
    Volume v = read_layout_region(header_.layout, g, file_order_box(box, g.dims, header_.flip));
    // Not `file_box == box`: a box symmetric on a flipped axis (the whole axis) still needs mirroring.
    if (!header_.flip[0] && !header_.flip[1] && !header_.flip[2]) return v;
    return mirrored_region(v, g, box, header_.flip);
  }

 private:
  Header header_;
  VolumeInfo info_;
};

}  // namespace

std::unique_ptr<VolumeSource> open_nrrd(const fs::path& path) {
  return std::make_unique<NrrdSource>(path, HeaderParser(path).parse());
}

}  // namespace scrim::volume
