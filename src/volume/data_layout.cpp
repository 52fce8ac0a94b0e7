#include "data_layout.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <limits>
#include <type_traits>
#include <sstream>

#include "gzip_stream.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"

namespace scrim::volume {

namespace fs = std::filesystem;

namespace {

std::string dims_text(const Vec3i& d) { return cat(d.x, "×", d.y, "×", d.z); }

int64_t file_size(const fs::path& path, const DataLayout& layout) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    if (errno == ENOENT)
      throw Error(cat(layout.source, ": data file '", path.string(), "' does not exist; check the ",
                      "path (a detached header's 'data file:' is relative to the header's folder)"));
    throw Error(cat(layout.source, ": cannot read data file '", path.string(), "': ",
                    std::strerror(errno)));
  }
  if (S_ISDIR(st.st_mode))
    throw Error(cat(layout.source, ": data file '", path.string(), "' is a directory"));
  return static_cast<int64_t>(st.st_size);
}

// Offset of the byte after `lines` newline-terminated lines that start at `offset`.
int64_t skip_lines(const fs::path& path, int64_t offset, int64_t lines, const DataLayout& layout) {
  if (lines <= 0) return offset;
  std::ifstream in(path, std::ios::binary);
  in.seekg(offset);
  for (int64_t i = 0; i < lines; ++i) {
    std::string ignored;
    if (!std::getline(in, ignored))
      throw Error(cat(layout.source, ": 'line skip: ", lines, "' skips past the end of '",
                      path.string(), "'"));
  }
  return static_cast<int64_t>(in.tellg());
}

int64_t element_bytes(const DataLayout& layout) {
  return static_cast<int64_t>(scalar_size(layout.type));
}

// Offset in file f where its voxels begin, for raw encoding.
int64_t raw_data_offset(const DataLayout& layout, std::size_t f) {
  const fs::path& path = layout.files[f];
  int64_t start = skip_lines(path, f == 0 ? layout.start_offset : 0, layout.line_skip, layout);
  if (layout.byte_skip >= 0) return start + layout.byte_skip;
  return file_size(path, layout) - layout.elements_per_file * element_bytes(layout);
}

void byte_swap(std::span<std::byte> bytes, std::size_t size) {
  for (std::size_t i = 0; i + size <= bytes.size(); i += size)
    std::reverse(bytes.begin() + static_cast<std::ptrdiff_t>(i),
                 bytes.begin() + static_cast<std::ptrdiff_t>(i + size));
}

// A contiguous run of voxels: `count` voxels from logical stream index `src` to volume index
// `dst` (both in voxels).
struct Run {
  int64_t src, dst, count;
};

// The runs that fill `box`, merged wherever both sides are contiguous (a box of whole rows
// becomes one run per slab).
std::vector<Run> runs_of(const Vec3i& dims, const Box3i& box) {
  std::vector<Run> runs;
  Vec3i n = box.size();
  for (int64_t z = box.lo.z; z < box.hi.z; ++z)
    for (int64_t y = box.lo.y; y < box.hi.y; ++y) {
      int64_t src = (z * dims.y + y) * dims.x + box.lo.x;
      int64_t dst = ((z - box.lo.z) * n.y + (y - box.lo.y)) * n.x;
      if (!runs.empty() && runs.back().src + runs.back().count == src &&
          runs.back().dst + runs.back().count == dst)
        runs.back().count += n.x;
      else
        runs.push_back({src, dst, n.x});
    }
  return runs;
}

void truncated(const DataLayout& layout, const fs::path& path, int64_t have, int64_t need) {
  std::string which = layout.files.size() > 1 ? cat(" (one of ", layout.files.size(), " files)") : "";
  throw Error(cat("'", path.string(), "'", which, " holds ", have, " bytes of voxel data, ",
                  dims_text(layout.dims), " ", scalar_name(layout.type), " needs ",
                  layout.elements_per_file * element_bytes(layout),
                  layout.files.size() > 1 ? " per file" : "",
                  need > have ? "; the file is truncated, or the sizes or type are wrong"
                              : "; the file is larger than the sizes and type say: check them (or "
                                "skip a header with --header-skip / 'byte skip:')"));
}

// The skips before the voxels (line skip to `after_lines`, then the byte skip to `data`) that
// leave no voxel data in a file of `size` bytes: named, instead of "holds 0 bytes".
void skips_past_end(const DataLayout& layout, const fs::path& path, int64_t size, int64_t after_lines, int64_t data,
                    int64_t need) {
  if (need == 0 || data < size) return;
  std::string skips;
  if (layout.line_skip > 0 && after_lines >= size) skips = cat("'line skip: ", layout.line_skip, "'");
  else if (data > after_lines) skips = cat(layout.byte_skip_name, " ", layout.byte_skip);
  else return;  // nothing skipped: an empty data part, which `truncated` reports
  throw Error(cat("'", path.string(), "' is ", size, " bytes long, and ", skips, " skips to byte ", data,
                  ", past its end, before any voxel data (", dims_text(layout.dims), " ", scalar_name(layout.type), " needs ",
                  need, " bytes); check the skip"));
}

void read_raw(const DataLayout& layout, const std::vector<Run>& runs, std::byte* dst) {
  const int64_t es = element_bytes(layout);
  std::vector<int64_t> offsets(layout.files.size(), -1);
  std::vector<int> fds(layout.files.size(), -1);
  struct Closer {
    std::vector<int>& fds;
    ~Closer() {
      for (int fd : fds)
        if (fd >= 0) ::close(fd);
    }
  } closer{fds};
  for (const Run& run : runs) {
    int64_t src = run.src, out = run.dst, left = run.count;
    while (left > 0) {
      auto f = static_cast<std::size_t>(src / layout.elements_per_file);
      int64_t in_file = src % layout.elements_per_file;
      int64_t count = std::min(left, layout.elements_per_file - in_file);
      if (fds[f] < 0) {
        fds[f] = ::open(layout.files[f].c_str(), O_RDONLY);
        if (fds[f] < 0)
          throw Error(cat("cannot open data file '", layout.files[f].string(), "': ",
                          std::strerror(errno)));
        offsets[f] = raw_data_offset(layout, f);
      }
      auto* p = reinterpret_cast<char*>(dst + out * es);
      int64_t want = count * es, pos = offsets[f] + in_file * es;
      while (want > 0) {
        ssize_t got = ::pread(fds[f], p, static_cast<std::size_t>(want), pos);
        if (got < 0 && errno == EINTR) continue;
        if (got <= 0)
          throw Error(cat("reading '", layout.files[f].string(), "' failed at byte ", pos, ": ",
                          got < 0 ? std::strerror(errno) : "unexpected end of file"));
        p += got;
        pos += got;
        want -= got;
      }
      src += count;
      out += count;
      left -= count;
    }
  }
}

void read_gzip(const DataLayout& layout, std::vector<Run> runs, std::byte* dst) {
  const int64_t es = element_bytes(layout);
  const int64_t per_file = layout.elements_per_file;
  std::size_t run_index = 0;
  for (std::size_t f = 0; f < layout.files.size() && run_index < runs.size(); ++f) {
    const int64_t file_begin = static_cast<int64_t>(f) * per_file, file_end = file_begin + per_file;
    if (runs[run_index].src >= file_end) continue;  // nothing wanted from this file
    int64_t start = skip_lines(layout.files[f], f == 0 ? layout.start_offset : 0, layout.line_skip,
                               layout);
    GzipStream gz(layout.files[f], start);
    auto need_bytes = [&](int64_t have) { truncated(layout, layout.files[f], have, per_file * es); };
    if (layout.byte_skip > 0) {
      const std::size_t skipped = gz.skip(static_cast<std::size_t>(layout.byte_skip));
      if (skipped < static_cast<std::size_t>(layout.byte_skip))
        throw Error(cat("'", layout.files[f].string(), "' decompresses to ", skipped, " bytes, and ", layout.byte_skip_name, " ",
                        layout.byte_skip, " skips past their end, before any voxel data (", dims_text(layout.dims), " ",
                        scalar_name(layout.type), " needs ", per_file * es, " bytes); check the skip"));
    }
    int64_t pos = file_begin;  // logical voxel the stream is at
    while (run_index < runs.size() && runs[run_index].src < file_end) {
      Run& run = runs[run_index];
      if (run.src > pos) {
        auto want = static_cast<std::size_t>((run.src - pos) * es);
        std::size_t got = gz.skip(want);
        if (got < want) need_bytes((pos - file_begin) * es + static_cast<int64_t>(got));
        pos = run.src;
      }
      int64_t count = std::min(run.count, file_end - run.src);
      auto want = static_cast<std::size_t>(count * es);
      std::size_t got = gz.read(dst + run.dst * es, want);
      if (got < want) need_bytes((pos - file_begin) * es + static_cast<int64_t>(got));
      pos += count;
      if (count == run.count) {
        ++run_index;
      } else {  // the run continues in the next file
        run.src += count;
        run.dst += count;
        run.count -= count;
      }
    }
    // A whole-file read can also tell whether the file holds more than it should.
    if (pos == file_end && !gz.at_end())
      throw Error(cat("'", layout.files[f].string(), "' decompresses to more than the ",
                      per_file * es, " bytes that ", dims_text(layout.dims), " ",
                      scalar_name(layout.type),
                      " needs; check the sizes and type in the header"));
  }
}

// The text of one ascii data file from `offset`, its values one token at a time (separated by
// white space or commas), with the line each is on — for messages that name a bad token.
class AsciiTokens {
 public:
  AsciiTokens(const fs::path& path, int64_t offset) : in_(path, std::ios::binary) {
    // The line the data starts on: the newlines before it, plus one.
    std::string before(static_cast<std::size_t>(std::max<int64_t>(offset, 0)), '\0');
    in_.read(before.data(), static_cast<std::streamsize>(before.size()));
    line_ = 1 + std::count(before.begin(), before.end(), '\n');
    in_.clear();
    in_.seekg(offset);
  }
  // The next token, or false at the end of the file.
  bool next(std::string& token) {
    token.clear();
    int c;
    while ((c = in_.get()) != EOF && separator(c))
      if (c == '\n') ++line_;
    if (c == EOF) return false;
    token_line_ = line_;
    do token.push_back(static_cast<char>(c));
    while ((c = in_.get()) != EOF && !separator(c));
    if (c == '\n') ++line_;
    return true;
  }
  int64_t line() const { return token_line_; }  // of the last token

 private:
  static bool separator(int c) { return c == ',' || std::isspace(c); }
  std::ifstream in_;
  int64_t line_ = 1, token_line_ = 1;
};

void read_ascii(const DataLayout& layout, const std::vector<Run>& runs, std::byte* dst) {
  const int64_t es = element_bytes(layout);
  const int64_t per_file = layout.elements_per_file;
  std::vector<std::byte> all(static_cast<std::size_t>(per_file * es));
  for (std::size_t f = 0; f < layout.files.size(); ++f) {
    const std::string name = layout.files[f].string();
    AsciiTokens tokens(layout.files[f], skip_lines(layout.files[f], f == 0 ? layout.start_offset : 0, layout.line_skip, layout));
    dispatch(layout.type, [&](auto t) {
      using T = decltype(t);
      T* values = reinterpret_cast<T*>(all.data());
      std::string token;
      for (int64_t i = 0; i < per_file; ++i) {
        if (!tokens.next(token))
          throw Error(cat("'", name, "' holds ", i, " ascii values, ", dims_text(layout.dims), " needs ", per_file,
                          layout.files.size() > 1 ? " per file" : ""));
        const std::string where = cat("'", name, "':", tokens.line(), ": ascii value ",
                                      token.size() > 40 ? token.substr(0, 37) + "..." : token, " (number ", i + 1, ")");
        errno = 0;
        char* end = nullptr;
        const double v = std::strtod(token.c_str(), &end);
        if (end != token.c_str() + token.size())
          throw Error(cat(where, " is not a number; fix it, or check that the data is ascii ('encoding: ascii')"));
        const bool nan_or_inf = to_lower(token).find_first_of("ni") != std::string::npos;  // nan, inf, infinity
        if constexpr (std::is_integral_v<T>) {
          if (!(v >= static_cast<double>(std::numeric_limits<T>::lowest()) &&
                v <= static_cast<double>(std::numeric_limits<T>::max())))
            throw Error(cat(where, " does not fit the header's type ", scalar_name(layout.type),
                            "; fix the value or declare a wider type"));
        } else {
          // NaN and Inf are data (replaced like a raw file's, with a warning); a number beyond
          // the type's range is an error.
          if (!nan_or_inf && (errno == ERANGE || std::fabs(v) > static_cast<double>(std::numeric_limits<T>::max())) &&
              std::fabs(v) >= 1)
            throw Error(cat(where, " is beyond the range of the header's type ", scalar_name(layout.type),
                            "; fix the value or declare a wider type"));
        }
        values[i] = static_cast<T>(v);
      }
    });
    const int64_t file_begin = static_cast<int64_t>(f) * per_file;
    for (const Run& run : runs) {
      int64_t b = std::max(run.src, file_begin), e = std::min(run.src + run.count, file_begin + per_file);
      if (b < e)
        std::memcpy(dst + (run.dst + b - run.src) * es, all.data() + (b - file_begin) * es,
                    static_cast<std::size_t>((e - b) * es));
    }
  }
}

}  // namespace

void check_layout(const DataLayout& layout) {
  const int64_t need = layout.elements_per_file * element_bytes(layout);
  for (std::size_t f = 0; f < layout.files.size(); ++f) {
    int64_t size = file_size(layout.files[f], layout);
    int64_t start = skip_lines(layout.files[f], f == 0 ? layout.start_offset : 0, layout.line_skip,
                               layout);
    // Compressed and text data are checked while reading, but a file too small to hold the
    // voxels at all is rejected now, before a read allocates what the header claims.
    const auto stored = static_cast<uint64_t>(std::max<int64_t>(size - start, 0));
    if (layout.encoding != Encoding::Raw) skips_past_end(layout, layout.files[f], size, start, start, need);
    if (layout.encoding == Encoding::Gzip) {
      // Deflate's largest ratio is 1032:1 (258-byte matches in under two bits each).
      const uint64_t inflated = static_cast<uint64_t>(need) + static_cast<uint64_t>(std::max<int64_t>(layout.byte_skip, 0));
      if (inflated / 1032 > stored)
        throw Error(cat("'", layout.files[f].string(), "' holds ", stored, " bytes of gzip data, which inflate to at most ",
                        1032 * stored, " bytes, but ", dims_text(layout.dims), " ", scalar_name(layout.type),
                        " needs ", inflated, layout.files.size() > 1 ? " per file" : "",
                        ": the file is truncated, or the sizes or type are wrong"));
      continue;
    }
    if (layout.encoding == Encoding::Ascii) {
      // Every value takes a character, and a separator but the last. Claims under 1 MiB are left
      // to the read, which counts the values exactly.
      const uint64_t values = static_cast<uint64_t>(layout.elements_per_file);
      if (values > stored / 2 + 1 && need > (int64_t{1} << 20))
        throw Error(cat("'", layout.files[f].string(), "' holds ", stored, " bytes of text, room for at most ",
                        stored / 2 + 1, " ascii values, but ", dims_text(layout.dims), " needs ", values,
                        layout.files.size() > 1 ? " per file" : "",
                        ": the file is truncated, or the sizes are wrong"));
      continue;
    }
    if (layout.byte_skip < 0) {
      if (size - start < need) truncated(layout, layout.files[f], size - start, need);
      continue;
    }
    skips_past_end(layout, layout.files[f], size, start, start + layout.byte_skip, need);
    int64_t have = size - start - layout.byte_skip;
    if (have != need) truncated(layout, layout.files[f], std::max<int64_t>(have, 0), need);
  }
}

Volume read_layout_region(const DataLayout& layout, const Grid& grid, const Box3i& box) {
  Volume volume(grid, layout.type, box);
  if (box.empty()) return volume;
  std::vector<Run> runs = runs_of(layout.dims, box);
  std::byte* dst = volume.bytes().data();
  switch (layout.encoding) {
    case Encoding::Raw: read_raw(layout, runs, dst); break;
    case Encoding::Gzip: read_gzip(layout, runs, dst); break;
    case Encoding::Ascii: read_ascii(layout, runs, dst); return volume;  // text has no byte order
  }
  if (layout.endian != std::endian::native && scalar_size(layout.type) > 1)
    byte_swap(volume.bytes(), scalar_size(layout.type));
  return volume;
}

}  // namespace scrim::volume
