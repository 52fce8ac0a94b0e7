// The decoded bytes of one .vti array, read at increasing offsets: raw (appended) bytes straight
// from the file, or base64 text (binary, or appended with encoding="base64") decoded as it
// streams, up to the last byte asked for. Internal to the .vti reader.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "vti_xml.hpp"

namespace scrim::volume::vti {

class Bytes {
 public:
  virtual ~Bytes() = default;
  // The n decoded bytes from offset `at` (not below the end of the previous read).
  virtual void read(uint64_t at, void* dst, std::size_t n) = 0;
};

// The bytes from file offset `begin` on; `what` names the array in messages.
class RawBytes final : public Bytes {
 public:
  RawBytes(const File& file, int64_t begin, const std::string& what) : file_(file), begin_(begin), what_(what) {}
  void read(uint64_t at, void* dst, std::size_t n) override;

 private:
  const File& file_;
  int64_t begin_;
  const std::string& what_;
};

// The bytes the base64 text in [begin, end) of the file encodes; `line`: where the text starts.
class Base64Bytes final : public Bytes {
 public:
  Base64Bytes(const File& file, int64_t begin, int64_t end, int line, const std::string& what)
      : file_(file), what_(what), in_(file, begin, end, line) {}
  void read(uint64_t at, void* dst, std::size_t n) override;

 private:
  void decode(unsigned char* out, std::size_t n);
  void group();

  const File& file_;
  const std::string& what_;
  Cursor in_;
  uint64_t pos_ = 0;  // decoded bytes delivered or skipped
  unsigned char bytes_[3]{};
  std::size_t have_ = 0, used_ = 0;
};

}  // namespace scrim::volume::vti
