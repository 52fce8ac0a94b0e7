// GzipStream: sequential decompression of a gzip (or zlib) stream that starts at a byte offset
// of a file, including files of several concatenated gzip members.
#pragma once

#include <zlib.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <vector>

namespace scrim::volume {

class GzipStream {
 public:
  GzipStream(const std::filesystem::path& path, int64_t offset);
  ~GzipStream();
  GzipStream(const GzipStream&) = delete;
  GzipStream& operator=(const GzipStream&) = delete;

  // Decompresses up to `bytes` into dst; returns how many were produced (fewer at the end).
  std::size_t read(void* dst, std::size_t bytes);
  // Discards `bytes` of decompressed data; returns how many were discarded.
  std::size_t skip(std::size_t bytes);
  // True when no decompressed byte is left.
  bool at_end();

 private:
  bool refill();
  // Skips zero bytes after a member; true when another member follows.
  bool skip_padding();
  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
  z_stream z_{};
  std::vector<unsigned char> in_;
  bool eof_ = false, stream_end_ = false;
};

}  // namespace scrim::volume
