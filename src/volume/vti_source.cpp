// VTK XML ImageData reader (.vti, the "VTK XML Formats" of the VTK file-format document): one
// scalar point-data array of one or several Pieces; format ascii, binary (base64) and appended
// (raw or base64); vtkZLibDataCompressor or no compression; UInt32 or UInt64 headers; either
// byte order; versions 0.1, 1.0 and 2.x; Direction identity or diagonal ±1 (a negative entry
// flips the axis on read, as NRRD's negative space directions do).
//
// Our own reader, not VTK's: the core library must not depend on VTK, and each rank reads only
// its brick — vtkXMLImageDataReader always reads (and decompresses) a whole piece. Here a
// read_region of appended raw data reads only the rows of the box; compressed data inflates only
// the blocks that hold those rows. Text encodings (ascii, base64) have no random access: ascii is
// parsed whole (to check the value count), base64 is decoded up to the box's last byte.
//
// The XML is scanned by a small tag/attribute scanner that streams the file (vti_xml): inline
// array text is skipped at open and read again by read_region, so neither the file nor the
// voxels are held. The raw and base64 decoders are in vti_bytes; this file holds the document
// scan, the three data paths and the checks of every field.
#include <zlib.h>

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <type_traits>

#include "scrim/base/strings.hpp"
#include "volume_sources.hpp"
#include "vti_bytes.hpp"
#include "vti_xml.hpp"

namespace scrim::volume {

namespace fs = std::filesystem;

namespace {

using vti::Base64Bytes;
using vti::Bytes;
using vti::Cursor;
using vti::File;
using vti::RawBytes;
using vti::Tag;
using vti::XmlScanner;

// ---------------------------------------------------------------------------------------------
// The document: what the XML says, before any array is chosen.

enum class Format { Ascii, Binary, Appended };

struct ArrayEntry {
  std::string name, type;
  std::string components = "1", tuples, format, offset;
  int64_t content_begin = 0, content_end = -1;  // inline arrays: the element's text
  int line = 0;
};

struct PieceEntry {
  Box3i box;  // in indices from the whole extent's low corner
  std::optional<std::string> scalars;
  std::vector<ArrayEntry> point_arrays;
  std::vector<std::string> cell_arrays;
  int line = 0;
};

struct Document {
  std::string version, byte_order, header_type, compressor;
  bool have_image = false;
  std::array<int64_t, 6> whole{};
  Vec3d origin{0, 0, 0}, spacing{1, 1, 1};
  std::array<double, 9> direction{1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::vector<PieceEntry> pieces;
  std::optional<std::string> appended_encoding;
  int64_t appended_start = -1;  // offset of the byte after AppendedData's '_'
};

std::string attr_or(const Tag& t, std::string_view key, std::string fallback) {
  const std::string* v = t.find(key);
  return v ? *v : fallback;
}

std::array<int64_t, 6> parse_extent(const XmlScanner& xml, const Tag& t, const char* key) {
  const std::string* v = t.find(key);
  if (!v) xml.fail(t.line, cat("<", t.name, "> has no ", key, " attribute"));
  std::vector<std::string> words = split(*v, " \t\r\n");
  std::array<int64_t, 6> e{};
  if (words.size() != 6) xml.fail(t.line, cat(key, "=\"", *v, "\" must hold 6 integers (x0 x1 y0 y1 z0 z1)"));
  for (std::size_t i = 0; i < 6; ++i) {
    try {
      e[i] = parse_integer(words[i], key);
    } catch (const Error& err) {
      xml.fail(t.line, err.what());
    }
    if (e[i] > (int64_t{1} << 40) || e[i] < -(int64_t{1} << 40)) xml.fail(t.line, cat(key, "=\"", *v, "\" is out of range"));
  }
  for (int a = 0; a < 3; ++a)
    if (e[2 * a + 1] < e[2 * a])
      xml.fail(t.line, cat(key, "=\"", *v, "\" is empty on axis ", "xyz"[a],
                           ": scrim reads volumes of at least one point per axis"));
  return e;
}

std::vector<double> parse_numbers(const XmlScanner& xml, const Tag& t, const char* key, std::size_t count) {
  std::vector<double> v;
  try {
    for (const std::string& w : split(*t.find(key), " \t\r\n")) v.push_back(parse_double(w, key));
  } catch (const Error& err) {
    xml.fail(t.line, err.what());
  }
  if (v.size() != count) xml.fail(t.line, cat(key, "=\"", *t.find(key), "\" must hold ", count, " numbers"));
  for (double d : v)
    if (!std::isfinite(d)) xml.fail(t.line, cat(key, "=\"", *t.find(key), "\" must be finite"));
  return v;
}

Document scan(const File& file) {
  XmlScanner xml(file);
  Document doc;
  std::vector<Tag> open;          // the elements open at this point
  ArrayEntry* text_of = nullptr;  // the inline DataArray whose text runs up to the next tag
  auto in = [&](std::initializer_list<const char*> path) {
    if (open.size() != path.size()) return false;
    std::size_t i = 0;
    for (const char* p : path)
      if (open[i++].name != p) return false;
    return true;
  };
  {
    Cursor& c = xml.cursor();
    if (c.peek() == 0xEF) c.skip_past("\xBB\xBF");  // UTF-8 byte order mark
    c.skip_space();
    if (c.peek() != '<') throw Error(cat(file.name(), ": not a VTK XML file (it does not start with '<')"));
  }
  bool seen_root = false;
  while (std::optional<Tag> tag = xml.next()) {
    Tag& t = *tag;
    seen_root = true;
    if (text_of) {
      text_of->content_end = t.begin;
      text_of = nullptr;
    }
    if (t.closing) {
      if (open.empty() || open.back().name != t.name)
        xml.fail(t.line, open.empty() ? cat("</", t.name, "> closes nothing")
                                      : cat("</", t.name, "> closes <", open.back().name, "> of line ",
                                            open.back().line, ": not well-formed XML"));
      open.pop_back();
      if (open.empty()) break;  // </VTKFile>
      continue;
    }
    if (open.empty()) {
      if (t.name != "VTKFile")
        xml.fail(t.line, cat("the root element is <", t.name, ">, not <VTKFile>: not a VTK XML file"));
      std::string type = attr_or(t, "type", "");
      if (type != "ImageData")
        xml.fail(t.line,
                 cat("this is a VTK ", type.empty() ? "(untyped)" : type, " file; scrim reads ",
                     "ImageData (.vti) only: resample the data onto an image (ParaView: Resample To Image)"));
      doc.version = attr_or(t, "version", "0.1");
      doc.byte_order = attr_or(t, "byte_order", "");
      doc.header_type = attr_or(t, "header_type", "UInt32");
      doc.compressor = attr_or(t, "compressor", "");
      const std::string& v = doc.version;
      if (v != "0.1" && v != "1.0" && !(v.size() > 2 && v.rfind("2.", 0) == 0))
        xml.fail(t.line, cat("VTK XML version ", v, " is not supported (scrim reads 0.1, 1.0 and 2.x)"));
      if (!doc.byte_order.empty() && doc.byte_order != "LittleEndian" && doc.byte_order != "BigEndian")
        xml.fail(t.line, cat("byte_order=\"", doc.byte_order, "\" must be LittleEndian or BigEndian"));
      if (doc.header_type != "UInt32" && doc.header_type != "UInt64")
        xml.fail(t.line, cat("header_type=\"", doc.header_type, "\" must be UInt32 or UInt64"));
    } else if (in({"VTKFile"}) && t.name == "ImageData") {
      if (doc.have_image) xml.fail(t.line, "the file holds a second <ImageData>");
      doc.have_image = true;
      doc.whole = parse_extent(xml, t, "WholeExtent");
      if (t.find("Origin")) {
        auto o = parse_numbers(xml, t, "Origin", 3);
        doc.origin = {o[0], o[1], o[2]};
      }
      if (t.find("Spacing")) {
        auto s = parse_numbers(xml, t, "Spacing", 3);
        doc.spacing = {s[0], s[1], s[2]};
      }
      if (t.find("Direction")) {
        auto d = parse_numbers(xml, t, "Direction", 9);
        std::copy(d.begin(), d.end(), doc.direction.begin());
      }
    } else if (in({"VTKFile", "ImageData"}) && t.name == "Piece") {
      auto e = parse_extent(xml, t, "Extent");
      PieceEntry p;
      p.line = t.line;
      for (int a = 0; a < 3; ++a) {
        if (e[2 * a] < doc.whole[2 * a] || e[2 * a + 1] > doc.whole[2 * a + 1])
          xml.fail(t.line,
                   cat("the piece's Extent=\"", *t.find("Extent"), "\" is not inside the WholeExtent"));
        p.box.lo[a] = e[2 * a] - doc.whole[2 * a];
        p.box.hi[a] = e[2 * a + 1] + 1 - doc.whole[2 * a];
      }
      doc.pieces.push_back(std::move(p));
    } else if (in({"VTKFile", "ImageData", "Piece"}) && t.name == "PointData") {
      if (const std::string* s = t.find("Scalars")) doc.pieces.back().scalars = *s;
    } else if (in({"VTKFile", "ImageData", "Piece", "CellData"}) && t.name == "DataArray") {
      doc.pieces.back().cell_arrays.push_back(attr_or(t, "Name", ""));
    } else if (in({"VTKFile", "ImageData", "Piece", "PointData"}) && t.name == "DataArray") {
      ArrayEntry a;
      a.line = t.line;
      a.name = attr_or(t, "Name", "");
      a.type = attr_or(t, "type", "");
      a.components = attr_or(t, "NumberOfComponents", "1");
      a.tuples = attr_or(t, "NumberOfTuples", "");
      a.format = attr_or(t, "format", "");
      a.offset = attr_or(t, "offset", "");
      a.content_begin = a.content_end = t.end;
      doc.pieces.back().point_arrays.push_back(std::move(a));
      if (!t.empty) text_of = &doc.pieces.back().point_arrays.back();
    } else if (in({"VTKFile"}) && t.name == "AppendedData") {
      doc.appended_encoding = attr_or(t, "encoding", "");
      Cursor& c = xml.cursor();
      c.skip_space();
      if (c.get() != '_')
        xml.fail(t.line,
                 "<AppendedData> must be followed by '_' and the data: the file is not a VTK XML file or is "
                 "damaged");
      doc.appended_start = c.offset();
      break;  // the rest is binary data, not XML
    }
    if (!t.empty) open.push_back(std::move(t));
  }
  if (doc.appended_start < 0 && !open.empty())
    xml.truncated(open.back().line, cat("<", open.back().name, ">"));
  if (!seen_root) throw Error(cat(file.name(), ": not a VTK XML file (it holds no <VTKFile> element)"));
  if (!doc.have_image) throw Error(cat(file.name(), ": the file holds no <ImageData> element"));
  if (doc.pieces.empty()) throw Error(cat(file.name(), ": <ImageData> holds no <Piece>"));
  return doc;
}

// ---------------------------------------------------------------------------------------------
// The chosen array in one piece: where its bytes lie and how they are encoded.

struct BlockHeader {
  uint64_t count = 0, size = 0, last_size = 0;
  std::vector<uint64_t> starts;  // count + 1 offsets of the compressed blocks, from the first
  uint64_t length(uint64_t b) const { return b + 1 == count && last_size != 0 ? last_size : size; }
};

struct PieceArray {
  Box3i box;
  Format format = Format::Ascii;
  bool base64 = false;         // binary, or appended with encoding="base64"
  int64_t begin = 0, end = 0;  // the file range of the encoded bytes (appended: up to the end)
  int line = 0;                // of the DataArray, where an inline array's text starts
  uint64_t data_start = 0;     // decoded offset of the first payload byte (after the header)
  bool compressed = false;
  BlockHeader blocks;
  std::string what;  // "array 'f' (line 5)", for messages
};

std::unique_ptr<Bytes> bytes_of(const File& file, const PieceArray& a) {
  if (a.base64) return std::make_unique<Base64Bytes>(file, a.begin, a.end, a.line, a.what);
  return std::make_unique<RawBytes>(file, a.begin, a.what);
}

// A contiguous run of voxels: `count` from index `src` of the piece's array to index `dst` of
// the output buffer.
struct Run {
  int64_t src, dst, count;
};

// ---------------------------------------------------------------------------------------------
// The source.

class VtiSource final : public VolumeSource {
 public:
  VtiSource(const fs::path& path, const std::string& array) : path_(path), name_(path.string()) {
    File file(path, name_);
    Document doc = scan(file);
    check_coverage(doc);
    choose(doc, array);
    geometry(doc);
    if (!doc.byte_order.empty())
      endian_ = doc.byte_order == "BigEndian" ? std::endian::big : std::endian::little;
    word_ = doc.header_type == "UInt64" ? 8 : 4;
    for (std::size_t p = 0; p < doc.pieces.size(); ++p) prepare(file, doc, p);
  }

  const VolumeInfo& info() const override { return info_; }
  std::vector<fs::path> files() const override { return {path_}; }

  Volume read_region(const Box3i& requested) const override {
    const Grid& g = info_.grid;
    Box3i box = intersect(requested, g.index_box());
    Volume out(g, info_.type, box);
    if (box.empty()) return out;
    // The box in the file's index order (mirrored on flipped axes).
    Box3i fbox = box;
    for (int a = 0; a < 3; ++a)
      if (flip_[static_cast<std::size_t>(a)]) {
        fbox.lo[a] = g.dims[a] - box.hi[a];
        fbox.hi[a] = g.dims[a] - box.lo[a];
      }
    const bool flipped = flip_[0] || flip_[1] || flip_[2];
    Volume file_order = flipped ? Volume(g, info_.type, fbox) : Volume();
    std::byte* dst = (flipped ? file_order : out).bytes().data();
    File file(path_, name_);
    for (const PieceArray& a : pieces_) {
      Box3i part = intersect(fbox, a.box);
      if (!part.empty()) read_piece(file, a, runs(a.box, part, fbox), dst);
    }
    if (flipped) mirror(file_order, out);
    return out;
  }

 private:
  [[noreturn]] void fail(const std::string& why) const { throw Error(cat(name_, ": ", why)); }

  // Several pieces must together hold every point of the whole extent (they may overlap on
  // shared faces, as VTK's pieces do).
  void check_coverage(const Document& doc) const {
    if (doc.pieces.size() == 1 && doc.pieces[0].box == whole_box(doc)) return;
    std::array<std::vector<int64_t>, 3> cuts;
    for (int a = 0; a < 3; ++a) {
      auto& c = cuts[static_cast<std::size_t>(a)];
      c = {0, whole_box(doc).hi[a]};
      for (const PieceEntry& p : doc.pieces) c.insert(c.end(), {p.box.lo[a], p.box.hi[a]});
      std::sort(c.begin(), c.end());
      c.erase(std::unique(c.begin(), c.end()), c.end());
    }
    const std::size_t nx = cuts[0].size() - 1, ny = cuts[1].size() - 1, nz = cuts[2].size() - 1;
    if (nx * ny * nz > (std::size_t{1} << 24))
      fail(cat("the file's ", doc.pieces.size(), " pieces are too many for scrim to check"));
    std::vector<char> covered(nx * ny * nz, 0);
    auto at = [&](int a, int64_t v) {
      const auto& c = cuts[static_cast<std::size_t>(a)];
      return static_cast<std::size_t>(std::lower_bound(c.begin(), c.end(), v) - c.begin());
    };
    for (const PieceEntry& p : doc.pieces)
      for (std::size_t z = at(2, p.box.lo.z); z < at(2, p.box.hi.z); ++z)
        for (std::size_t y = at(1, p.box.lo.y); y < at(1, p.box.hi.y); ++y)
          for (std::size_t x = at(0, p.box.lo.x); x < at(0, p.box.hi.x); ++x)
            covered[(z * ny + y) * nx + x] = 1;
    for (std::size_t z = 0; z < nz; ++z)
      for (std::size_t y = 0; y < ny; ++y)
        for (std::size_t x = 0; x < nx; ++x)
          if (!covered[(z * ny + y) * nx + x])
            fail(cat("the file's ", doc.pieces.size(), " pieces leave point (", cuts[0][x] + doc.whole[0], ",",
                     cuts[1][y] + doc.whole[2], ",", cuts[2][z] + doc.whole[4],
                     ") of the WholeExtent without data; scrim needs pieces that cover the whole extent"));
  }

  static Box3i whole_box(const Document& doc) {
    return {
        {0, 0, 0},
        {doc.whole[1] - doc.whole[0] + 1, doc.whole[3] - doc.whole[2] + 1, doc.whole[5] - doc.whole[4] + 1}};
  }

  static std::string names(const std::vector<ArrayEntry>& arrays, bool scalar_only) {
    std::string s;
    for (const ArrayEntry& a : arrays)
      if (!scalar_only || a.components == "1") s += cat(s.empty() ? "" : ", ", "'", a.name, "'");
    return s.empty() ? "none" : s;
  }

  // Picks the array: the named one, else PointData's Scalars, else the first.
  void choose(const Document& doc, const std::string& wanted) {
    const PieceEntry& first = doc.pieces[0];
    const auto& arrays = first.point_arrays;
    auto find = [&](const std::string& n) {
      return std::find_if(arrays.begin(), arrays.end(), [&](const ArrayEntry& a) { return a.name == n; });
    };
    if (!wanted.empty()) {
      if (find(wanted) == arrays.end()) {
        bool is_cell =
            std::find(first.cell_arrays.begin(), first.cell_arrays.end(), wanted) != first.cell_arrays.end();
        fail(cat("the file has no point-data array '", wanted, "'",
                 is_cell ? " (it is a cell-data array; scrim reads point data: convert it with ParaView's "
                           "Cell Data to Point Data)"
                         : "",
                 "; its point-data arrays are ", names(arrays, false), " (choose one with ", name_,
                 ":NAME)"));
      }
      index_ = static_cast<std::size_t>(find(wanted) - arrays.begin());
    } else if (first.scalars && !first.scalars->empty()) {
      if (find(*first.scalars) == arrays.end())
        fail(cat("<PointData Scalars=\"", *first.scalars, "\"> names no array of the point data (",
                 names(arrays, false), "); fix the attribute or choose an array with ", name_, ":NAME"));
      index_ = static_cast<std::size_t>(find(*first.scalars) - arrays.begin());
    } else if (arrays.empty()) {
      fail(cat("the file has no point-data arrays", first.cell_arrays.empty()
                                               ? ""
                                               : " (only cell data, which scrim does not read: convert it "
                                                 "with ParaView's Cell Data to Point Data)"));
    } else {
      index_ = 0;
    }
    array_ = arrays[index_].name;
    const ArrayEntry& a = arrays[index_];
    std::string what = cat("array '", array_, "' (line ", a.line, ")");
    if (a.components != "1") {
      try {
        parse_integer(a.components, "NumberOfComponents");
      } catch (const Error&) {
        fail(cat(what, ": NumberOfComponents=\"", a.components, "\" is not a number"));
      }
      fail(cat("point-data array '", array_, "' has ", a.components,
               " components; scrim renders one scalar per ", "point: choose a scalar array with ", name_,
               ":NAME (scalar arrays here: ", names(arrays, true),
               "), or extract one component first (ParaView: Calculator, e.g. mag(", array_, ") or ", array_,
               "_X)"));
    }
    static const std::pair<const char*, ScalarType> kTypes[] = {
        {"Int8", ScalarType::Int8},       {"UInt8", ScalarType::UInt8},    {"Int16", ScalarType::Int16},
        {"UInt16", ScalarType::UInt16},   {"Int32", ScalarType::Int32},    {"UInt32", ScalarType::UInt32},
        {"Float32", ScalarType::Float32}, {"Float64", ScalarType::Float64}};
    const auto* t =
        std::find_if(std::begin(kTypes), std::end(kTypes), [&](const auto& k) { return a.type == k.first; });
    if (t == std::end(kTypes))
      fail(cat(what, " has type ", a.type.empty() ? "(none)" : a.type,
               ", which scrim does not read; it reads Int8, ",
               "UInt8, Int16, UInt16, Int32, UInt32, Float32 and Float64: convert the array (e.g. with ",
               "vtkImageCast or ParaView's Pass Arrays + Calculator) or choose another with ", name_,
               ":NAME"));
    info_.type = t->second;
  }

  void geometry(const Document& doc) {
    Grid& g = info_.grid;
    g.dims = whole_box(doc).hi;
    const std::array<double, 9>& d = doc.direction;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        if (r != c && std::fabs(d[static_cast<std::size_t>(3 * r + c)]) > 1e-9)
          fail(cat(
              "Direction=\"", d[0], " ", d[1], " ", d[2], " ", d[3], " ", d[4], " ", d[5], " ", d[6], " ",
              d[7], " ", d[8],
              "\" is not axis-aligned; rotated or permuted image axes are not supported: resample the data ",
              "onto an axis-aligned grid first (ParaView: Resample To Image)"));
    for (int a = 0; a < 3; ++a) {
      double da = d[static_cast<std::size_t>(4 * a)];
      if (std::fabs(std::fabs(da) - 1) > 1e-9)
        fail(cat("Direction entry ", da, " on axis ", "xyz"[a],
                 " must be 1 or -1 (the direction matrix must be orthonormal)"));
      // World position of file index i (an extent index): Origin + i · step.
      double step = (da < 0 ? -1.0 : 1.0) * doc.spacing[a];
      int64_t lo = doc.whole[static_cast<std::size_t>(2 * a)],
              hi = doc.whole[static_cast<std::size_t>(2 * a + 1)];
      flip_[static_cast<std::size_t>(a)] = step < 0;
      g.spacing[a] = std::fabs(step);
      g.origin[a] = doc.origin[a] + static_cast<double>(step < 0 ? hi : lo) * step;
    }
    validate(g, name_);
    info_.name = name_;
    info_.format = "vti";
  }

  // Finds the chosen array in piece p, checks it and reads its header.
  void prepare(const File& file, const Document& doc, std::size_t p) {
    const PieceEntry& piece = doc.pieces[p];
    const ArrayEntry* e = nullptr;
    if (!array_.empty()) {
      for (const ArrayEntry& a : piece.point_arrays)
        if (a.name == array_) e = &a;
    } else if (index_ < piece.point_arrays.size()) {
      e = &piece.point_arrays[index_];
    }
    if (!e) fail(cat("piece ", p + 1, " (line ", piece.line, ") has no point-data array '", array_, "'"));
    PieceArray a;
    a.box = piece.box;
    a.what = cat("array '", array_, "' (line ", e->line, ")");
    a.line = e->line;
    const ArrayEntry& first = doc.pieces[0].point_arrays[index_];
    if (e->type != first.type || e->components != first.components)
      fail(cat(a.what, " has type ", e->type, " and ", e->components, " components in piece ", p + 1,
               ", but ", first.type, " and ", first.components, " in piece 1"));
    const int64_t count = voxel_count(a.box);
    if (!e->tuples.empty() && e->tuples != std::to_string(count))
      fail(cat(a.what, ": NumberOfTuples=\"", e->tuples, "\" but its piece holds ", count, " points"));
    if (e->format == "ascii") {
      a.format = Format::Ascii;
    } else if (e->format == "binary") {
      a.format = Format::Binary;
      a.base64 = true;
    } else if (e->format == "appended") {
      a.format = Format::Appended;
      if (doc.appended_start < 0) fail(cat(a.what, " is appended, but the file has no <AppendedData>"));
      if (*doc.appended_encoding == "base64")
        a.base64 = true;
      else if (*doc.appended_encoding != "raw")
        fail(cat("<AppendedData encoding=\"", *doc.appended_encoding, "\"> must be raw or base64"));
    } else {
      fail(cat(a.what, " has format=\"", e->format, "\"; VTK XML arrays are ascii, binary or appended"));
    }
    if (a.format == Format::Appended) {
      long long off = -1;
      try {
        off = parse_integer(e->offset, "offset");
      } catch (const Error&) {
      }
      if (off < 0 || off > file.size())
        fail(cat(a.what, " has offset=\"", e->offset, "\", which is not an offset into the appended data"));
      a.begin = doc.appended_start + off;
      a.end = file.size();
    } else {
      a.begin = e->content_begin;
      a.end = e->content_end;
    }
    if (a.format != Format::Ascii) header(file, doc, a, count);
    // Every ascii value takes a character, and a separator but the last: a text too short for
    // a piece of over 1 MiB is rejected now, before a read allocates the extent (smaller ones are
    // left to the read, which counts the values exactly).
    const auto text = static_cast<uint64_t>(std::max<int64_t>(a.end - a.begin, 0));
    if (a.format == Format::Ascii && static_cast<uint64_t>(count) > text / 2 + 1 &&
        static_cast<uint64_t>(count) * scalar_size(info_.type) > (uint64_t{1} << 20))
      fail(cat(a.what, " has ", text, " bytes of ascii text, room for at most ", text / 2 + 1,
               " values, but its piece has ", count, " points: the file is truncated or damaged"));
    pieces_.push_back(std::move(a));
  }

  uint64_t word(Bytes& in, uint64_t at) const {
    unsigned char b[8];
    in.read(at, b, word_);
    return word(b);
  }
  uint64_t word(const unsigned char* b) const {
    uint64_t v = 0;
    for (std::size_t i = 0; i < word_; ++i)
      v |= uint64_t{b[endian_ == std::endian::little ? i : word_ - 1 - i]} << (8 * i);
    return v;
  }

  // The header before the payload: its byte count (uncompressed), or the block table.
  void header(const File& file, const Document& doc, PieceArray& a, int64_t count) const {
    if (doc.byte_order.empty())
      fail(cat("<VTKFile> has no byte_order attribute, which the binary ", a.what, " needs"));
    if (!doc.compressor.empty() && doc.compressor != "vtkZLibDataCompressor")
      fail(cat("compressor=\"", doc.compressor, "\" is not supported; scrim reads vtkZLibDataCompressor and ",
               "uncompressed data: rewrite the file with zlib or no compression "
               "(vtkXMLWriter::SetCompressorTypeToZLib)"));
    a.compressed = !doc.compressor.empty();
    const uint64_t need = static_cast<uint64_t>(count) * scalar_size(info_.type);
    std::unique_ptr<Bytes> in = bytes_of(file, a);
    const auto bound = static_cast<uint64_t>(file.size());
    if (!a.compressed) {
      uint64_t n = word(*in, 0);
      if (n != need)
        fail(cat(a.what, " holds ", n, " bytes, but its ", a.box.size().x, "×", a.box.size().y, "×",
                 a.box.size().z, " points of ", scalar_name(info_.type), " need ", need,
                 ": the file is damaged"));
      a.data_start = word_;
      check_fits(a, a.data_start + need);
      return;
    }
    BlockHeader& h = a.blocks;
    h.count = word(*in, 0);
    h.size = word(*in, word_);
    h.last_size = word(*in, 2 * word_);
    const bool sizes_ok = h.count == 0
                              ? need == 0
                              : h.size > 0 && h.last_size <= h.size && h.count <= need / h.size + 1 &&
                                    (h.count - 1) * h.size + (h.last_size ? h.last_size : h.size) == need;
    if (!sizes_ok)
      fail(cat(a.what, ": its compression header (", h.count, " blocks of ", h.size, " bytes, the last of ",
               h.last_size, ") does not hold the ", need, " bytes its points need: the file is damaged"));
    if (h.count > bound / word_)
      fail(cat(a.what, ": its compression header is larger than the file: the file is truncated"));
    std::vector<unsigned char> table(h.count * word_);
    in->read(3 * word_, table.data(), table.size());
    h.starts.assign(h.count + 1, 0);
    for (uint64_t b = 0; b < h.count; ++b) {
      uint64_t c = word(table.data() + b * word_);
      if (c > bound)
        fail(cat(a.what, ": block ", b, " is larger than the file: the file is truncated or damaged"));
      // zlib inflates at most 1032-fold: a block claiming more cannot be right (and would be
      // allocated before inflating).
      if (h.length(b) / 1032 > c)
        fail(cat(a.what, ": compressed block ", b, " of ", c, " bytes cannot inflate to the ", h.length(b),
                 " bytes its header says: the file is damaged"));
      h.starts[b + 1] = h.starts[b] + c;
    }
    a.data_start = (3 + h.count) * word_;
    check_fits(a, a.data_start + h.starts[h.count]);
  }

  // Whether the file can hold `encoded_end` decoded bytes from the array's start.
  void check_fits(const PieceArray& a, uint64_t encoded_end) const {
    uint64_t available = static_cast<uint64_t>(std::max<int64_t>(a.end - a.begin, 0));
    if (a.base64) available = available / 4 * 3 + 3;
    if (encoded_end > available)
      fail(cat(a.what, " needs ", encoded_end, " bytes of ",
               a.compressed ? "header and compressed blocks" : "header and data",
               ", but the file holds at most ", available,
               " after the array's start: the file is truncated"));
  }

  // The runs that fill `part` (inside the piece `piece`) into a buffer laid out as `buffer`.
  static std::vector<Run> runs(const Box3i& piece, const Box3i& part, const Box3i& buffer) {
    std::vector<Run> out;
    const Vec3i pn = piece.size(), bn = buffer.size();
    for (int64_t z = part.lo.z; z < part.hi.z; ++z)
      for (int64_t y = part.lo.y; y < part.hi.y; ++y) {
        int64_t src = ((z - piece.lo.z) * pn.y + (y - piece.lo.y)) * pn.x + (part.lo.x - piece.lo.x);
        int64_t dst = ((z - buffer.lo.z) * bn.y + (y - buffer.lo.y)) * bn.x + (part.lo.x - buffer.lo.x);
        int64_t n = part.hi.x - part.lo.x;
        if (!out.empty() && out.back().src + out.back().count == src &&
            out.back().dst + out.back().count == dst)
          out.back().count += n;
        else
          out.push_back({src, dst, n});
      }
    return out;
  }

  void read_piece(const File& file, const PieceArray& a, const std::vector<Run>& rs, std::byte* dst) const {
    const std::size_t es = scalar_size(info_.type);
    if (a.format == Format::Ascii) return read_ascii(file, a, rs, dst);
    std::unique_ptr<Bytes> in = bytes_of(file, a);
    if (a.compressed) {
      read_blocks(*in, a, rs, dst);
    } else {
      for (const Run& r : rs)
        in->read(a.data_start + static_cast<uint64_t>(r.src) * es, dst + r.dst * static_cast<int64_t>(es),
                 static_cast<std::size_t>(r.count) * es);
    }
    if (endian_ != std::endian::native && es > 1)
      for (const Run& r : rs)
        for (int64_t i = 0; i < r.count; ++i) {
          std::byte* v = dst + (r.dst + i) * static_cast<int64_t>(es);
          std::reverse(v, v + es);
        }
  }

  // Inflates the blocks that hold the runs' bytes, each once (runs go forward through the array).
  void read_blocks(Bytes& in, const PieceArray& a, const std::vector<Run>& rs, std::byte* dst) const {
    const BlockHeader& h = a.blocks;
    const std::size_t es = scalar_size(info_.type);
    std::vector<unsigned char> packed, block;
    uint64_t cached = h.count;
    for (const Run& r : rs) {
      const uint64_t lo = static_cast<uint64_t>(r.src) * es, hi = lo + static_cast<uint64_t>(r.count) * es;
      for (uint64_t b = lo / h.size; b < h.count && b * h.size < hi; ++b) {
        if (b != cached) {
          packed.resize(h.starts[b + 1] - h.starts[b]);
          in.read(a.data_start + h.starts[b], packed.data(), packed.size());
          block.resize(h.length(b));
          uLongf out_len = block.size();
          uLong in_len = packed.size();
          int rc = uncompress2(block.data(), &out_len, packed.data(), &in_len);
          if (rc != Z_OK || out_len != block.size())
            fail(cat(a.what, ": compressed block ", b, " of ", h.count, " does not inflate to its ",
                     block.size(),
                     " bytes (zlib: ", rc == Z_OK ? "wrong length" : (zError(rc) ? zError(rc) : "error"),
                     "): the file is corrupt"));
          cached = b;
        }
        const uint64_t b0 = b * h.size, from = std::max(lo, b0), to = std::min(hi, b0 + block.size());
        std::memcpy(dst + static_cast<int64_t>(static_cast<uint64_t>(r.dst) * es + (from - lo)),
                    block.data() + (from - b0), to - from);
      }
    }
  }

  // Parses every value (to check the count) and keeps those of the runs.
  void read_ascii(const File& file, const PieceArray& a, const std::vector<Run>& rs, std::byte* dst) const {
    Cursor in(file, a.begin, a.end, a.line);
    const int64_t count = voxel_count(a.box);
    dispatch(info_.type, [&](auto zero) {
      using T = decltype(zero);
      T* out = reinterpret_cast<T*>(dst);
      std::size_t r = 0;
      std::string token;
      for (int64_t i = 0;; ++i) {
        in.skip_space();
        int line = in.line();
        token.clear();
        for (int c; (c = in.peek()) >= 0 && !std::strchr(" \t\r\n", c);)
          token.push_back(static_cast<char>(in.get()));
        if (token.empty()) {
          if (i == count) break;
          fail(cat(a.what, " holds ", i, " ascii values, but its piece has ", count, " points"));
        }
        if (i == count)
          fail(cat(a.what, " holds more ascii values than the ", count, " points of its piece"));
        T v = parse_value<T>(token, a, line);
        while (r < rs.size() && i >= rs[r].src + rs[r].count) ++r;
        if (r < rs.size() && i >= rs[r].src) out[rs[r].dst + (i - rs[r].src)] = v;
      }
    });
  }

  template <typename T>
  T parse_value(const std::string& token, const PieceArray& a, int line) const {
    const char *b = token.data(), *e = token.data() + token.size();
    if (*b == '+') ++b;
    T v{};
    if constexpr (std::is_integral_v<T>) {
      int64_t i = 0;
      auto [p, ec] = std::from_chars(b, e, i);
      if (ec != std::errc() || p != e) {  // also accept integral values written as "3.0" or "1e2"
        double d = 0;
        auto [pd, ecd] = std::from_chars(b, e, d);
        if (ecd != std::errc() || pd != e || d != std::floor(d) || std::fabs(d) > 1e18)
          throw Error(cat(name_, ":", line, ": '", token, "' in ", a.what, " is not an integer"));
        i = static_cast<int64_t>(d);
      }
      if (i < static_cast<int64_t>(std::numeric_limits<T>::lowest()) ||
          i > static_cast<int64_t>(std::numeric_limits<T>::max()))
        throw Error(cat(name_, ":", line, ": value ", token, " in ", a.what, " does not fit its type ",
                        scalar_name(info_.type)));
      v = static_cast<T>(i);
    } else {
      auto [p, ec] = std::from_chars(b, e, v);
      if (ec != std::errc() || p != e)
        throw Error(cat(name_, ":", line, ": '", token, "' in ", a.what, " is not a ",
                        scalar_name(info_.type), " number"));
    }
    return v;
  }

  void mirror(const Volume& from, Volume& to) const {
    const Vec3i n = to.extent();
    const std::size_t es = scalar_size(info_.type);
    for (int64_t k = 0; k < n.z; ++k)
      for (int64_t j = 0; j < n.y; ++j)
        for (int64_t i = 0; i < n.x; ++i) {
          int64_t si = flip_[0] ? n.x - 1 - i : i, sj = flip_[1] ? n.y - 1 - j : j,
                  sk = flip_[2] ? n.z - 1 - k : k;
          std::memcpy(to.bytes().data() + ((k * n.y + j) * n.x + i) * static_cast<int64_t>(es),
                      from.bytes().data() + ((sk * n.y + sj) * n.x + si) * static_cast<int64_t>(es), es);
        }
  }

  fs::path path_;
  std::string name_;
  VolumeInfo info_;
  std::string array_;
  std::size_t index_ = 0;  // of the array in the first piece
  std::array<bool, 3> flip_{false, false, false};
  std::endian endian_ = std::endian::little;
  std::size_t word_ = 4;  // header word: UInt32 or UInt64
  std::vector<PieceArray> pieces_;
};

}  // namespace

std::unique_ptr<VolumeSource> open_vti(const fs::path& path, const std::string& array) {
  return std::make_unique<VtiSource>(path, array);
}

}  // namespace scrim::volume
