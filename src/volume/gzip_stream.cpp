#include "gzip_stream.hpp"

#include <cerrno>
#include <cstring>

#include "scrim/base/error.hpp"

namespace scrim::volume {

GzipStream::GzipStream(const std::filesystem::path& path, int64_t offset)
    : path_(path), in_(1 << 16) {
  file_ = std::fopen(path.c_str(), "rb");
  if (!file_)
    throw Error(cat("cannot open data file '", path.string(), "': ", std::strerror(errno)));
  if (std::fseek(file_, static_cast<long>(offset), SEEK_SET) != 0) {
    std::fclose(file_);
    throw Error(cat("'", path.string(), "' is shorter than its header says (", offset, " bytes)"));
  }
  // 15 + 32: accept a gzip or a zlib header.
  if (inflateInit2(&z_, 15 + 32) != Z_OK) {
    std::fclose(file_);
    throw Error("zlib could not start (out of memory?)");
  }
}

GzipStream::~GzipStream() {
  inflateEnd(&z_);
  if (file_) std::fclose(file_);
}

bool GzipStream::refill() {
  if (z_.avail_in > 0) return true;
  if (eof_) return false;
  std::size_t n = std::fread(in_.data(), 1, in_.size(), file_);
  if (n < in_.size()) eof_ = true;
  z_.next_in = in_.data();
  z_.avail_in = static_cast<uInt>(n);
  return n > 0;
}

std::size_t GzipStream::read(void* dst, std::size_t bytes) {
  auto* out = static_cast<unsigned char*>(dst);
  std::size_t done = 0;
  while (done < bytes) {
    if (stream_end_) {
      // Another gzip member may follow the one that ended (zero bytes after the last one are
      // padding, as gzip itself accepts).
      if (!skip_padding()) break;
      inflateReset(&z_);
      stream_end_ = false;
    }
    if (!refill()) {
      throw Error(cat("'", path_.string(), "' ends inside its compressed data (truncated gzip)"));
    }
    std::size_t chunk = std::min<std::size_t>(bytes - done, 1u << 30);
    z_.next_out = out + done;
    z_.avail_out = static_cast<uInt>(chunk);
    int rc = inflate(&z_, Z_NO_FLUSH);
    done += chunk - z_.avail_out;
    if (rc == Z_STREAM_END) {
      stream_end_ = true;
    } else if (rc != Z_OK && rc != Z_BUF_ERROR) {
      throw Error(cat("'", path_.string(), "' holds corrupt gzip data (", z_.msg ? z_.msg : "zlib error",
                      ")"));
    }
  }
  return done;
}

std::size_t GzipStream::skip(std::size_t bytes) {
  std::vector<unsigned char> sink(std::min<std::size_t>(bytes, 1 << 20));
  std::size_t done = 0;
  while (done < bytes) {
    std::size_t n = read(sink.data(), std::min(sink.size(), bytes - done));
    if (n == 0) break;
    done += n;
  }
  return done;
}

bool GzipStream::skip_padding() {
  while (refill()) {
    while (z_.avail_in > 0 && *z_.next_in == 0) {
      ++z_.next_in;
      --z_.avail_in;
    }
    if (z_.avail_in > 0) return true;
  }
  return false;
}

bool GzipStream::at_end() {
  unsigned char byte;
  return read(&byte, 1) == 0;
}

}  // namespace scrim::volume
