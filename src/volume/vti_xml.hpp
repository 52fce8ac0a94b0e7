// The VTK XML reader's file access and XML scanner: pread on a descriptor, a buffered forward
// cursor over a byte range, and a scanner of tags and their attributes that streams the file
// (text, comments, <?...?> and <!DOCTYPE> are skipped), so that neither the file nor the voxels
// are held. Internal to the .vti reader.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace scrim::volume::vti {

class File {
 public:
  // `name`: the file as messages name it.
  File(const std::filesystem::path& path, const std::string& name);
  ~File();
  File(const File&) = delete;
  File& operator=(const File&) = delete;

  int64_t size() const { return size_; }
  const std::string& name() const { return name_; }
  // Up to n bytes at `offset`; fewer only at the end of the file.
  std::size_t read_some(int64_t offset, void* dst, std::size_t n) const;

 private:
  std::string name_;
  int fd_ = -1;
  int64_t size_ = 0;
};

// Reads forward through [begin, end) of a file, counting lines (for messages).
class Cursor {
 public:
  Cursor(const File& file, int64_t begin, int64_t end, int line = 1)
      : file_(file), end_(std::min(end, file.size())), pos_(begin), line_(line) {}
  int peek() {
    if (at_ == len_ && !fill()) return -1;
    return static_cast<unsigned char>(buf_[at_]);
  }
  int get() {
    int c = peek();
    if (c >= 0) {
      ++at_;
      if (c == '\n') ++line_;
    }
    return c;
  }
  int64_t offset() const { return pos_ + static_cast<int64_t>(at_); }
  int line() const { return line_; }
  // Moves to the next `c` (not consumed); false at the end.
  bool skip_to(char c) {
    while (peek() >= 0) {
      const char* from = buf_.data() + at_;
      const void* hit = std::memchr(from, c, len_ - at_);
      std::size_t stop = hit ? static_cast<std::size_t>(static_cast<const char*>(hit) - from) : len_ - at_;
      line_ += static_cast<int>(std::count(from, from + stop, '\n'));
      at_ += stop;
      if (hit) return true;
    }
    return false;
  }
  // Moves past the next `s`; false at the end.
  bool skip_past(std::string_view s) {
    std::size_t matched = 0;
    for (int c; (c = get()) >= 0;) {
      auto at = [&](std::size_t i) { return static_cast<unsigned char>(s[i]); };
      matched = c == at(matched) ? matched + 1 : (c == at(0) ? 1 : 0);
      if (matched == s.size()) return true;
    }
    return false;
  }
  // The bytes buffered from the current position on (refilled when none are left); advance(n)
  // moves past n of them, which must hold no newline.
  std::string_view window() {
    if (peek() < 0) return {};
    return {buf_.data() + at_, len_ - at_};
  }
  void advance(std::size_t n) { at_ += n; }
  void skip_space() {
    while (peek() == ' ' || peek() == '\t' || peek() == '\n' || peek() == '\r') get();
  }

 private:
  bool fill() {
    pos_ += static_cast<int64_t>(len_);
    at_ = len_ = 0;
    if (pos_ >= end_) return false;
    buf_.resize(1 << 16);
    len_ =
        file_.read_some(pos_, buf_.data(), static_cast<std::size_t>(std::min<int64_t>(end_ - pos_, 1 << 16)));
    return len_ > 0;
  }
  const File& file_;
  int64_t end_, pos_;  // pos_: file offset of buf_[0]
  std::string buf_;
  std::size_t at_ = 0, len_ = 0;
  int line_;
};

// A tag and its attributes.
struct Tag {
  std::string name;
  std::vector<std::pair<std::string, std::string>> attributes;
  bool closing = false, empty = false;  // </name>, <name/>
  int64_t begin = 0, end = 0;           // offsets of '<' and of the byte after '>'
  int line = 0;

  const std::string* find(std::string_view key) const {
    for (const auto& [k, v] : attributes)
      if (k == key) return &v;
    return nullptr;
  }
};

class XmlScanner {
 public:
  explicit XmlScanner(const File& file) : file_(file), in_(file, 0, file.size()) {}
  Cursor& cursor() { return in_; }
  [[noreturn]] void fail(int line, const std::string& why) const;
  [[noreturn]] void truncated(int line, const std::string& what) const;
  // The next tag; none at the end of the file.
  std::optional<Tag> next();

 private:
  std::string word(const Tag& t);
  std::string unescape(const std::string& s, int line) const;

  const File& file_;
  Cursor in_;
};

}  // namespace scrim::volume::vti
