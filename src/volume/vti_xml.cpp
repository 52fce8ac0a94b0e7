// The .vti reader's file access and XML scanner (vti_xml.hpp).
#include "vti_xml.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>

#include "scrim/base/error.hpp"

namespace scrim::volume::vti {

File::File(const std::filesystem::path& path, const std::string& name) : name_(name) {
  fd_ = ::open(path.c_str(), O_RDONLY);
  if (fd_ < 0) throw Error(cat("cannot open '", name, "': ", std::strerror(errno)));
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || S_ISDIR(st.st_mode)) {
    ::close(fd_);
    throw Error(cat("'", name, "' is not a readable file"));
  }
  size_ = static_cast<int64_t>(st.st_size);
}

File::~File() { ::close(fd_); }

std::size_t File::read_some(int64_t offset, void* dst, std::size_t n) const {
  auto* p = static_cast<char*>(dst);
  std::size_t done = 0;
  while (done < n) {
    ssize_t got = ::pread(fd_, p + done, n - done, offset + static_cast<int64_t>(done));
    if (got < 0 && errno == EINTR) continue;
    if (got < 0)
      throw Error(cat("reading '", name_, "' at byte ", offset, " failed: ", std::strerror(errno)));
    if (got == 0) break;
    done += static_cast<std::size_t>(got);
  }
  return done;
}

void XmlScanner::fail(int line, const std::string& why) const {
  throw Error(cat(file_.name(), ":", line, ": ", why));
}

void XmlScanner::truncated(int line, const std::string& what) const {
  fail(line, cat("the file ends inside ", what, ": it is truncated"));
}

std::optional<Tag> XmlScanner::next() {
  for (;;) {
    if (!in_.skip_to('<')) return std::nullopt;
    Tag t;
    t.begin = in_.offset();
    t.line = in_.line();
    in_.get();
    int c = in_.peek();
    if (c == '?') {
      if (!in_.skip_past("?>")) truncated(t.line, "a <? ?> declaration");
      continue;
    }
    if (c == '!') {
      in_.get();
      if (in_.peek() == '-') {
        if (!in_.skip_past("-->")) truncated(t.line, "a comment");
      } else if (in_.peek() == '[') {
        fail(t.line, "CDATA sections are not supported in a .vti file");
      } else if (!in_.skip_past(">")) {
        truncated(t.line, "a <! > declaration");
      }
      continue;
    }
    if (c == '/') {
      in_.get();
      t.closing = true;
    }
    t.name = word(t);
    if (t.name.empty()) fail(t.line, "'<' is not followed by an element name: not well-formed XML");
    for (;;) {
      in_.skip_space();
      c = in_.get();
      if (c < 0) truncated(t.line, cat("the <", t.name, "> tag"));
      if (c == '>') break;
      if (c == '/' && !t.closing) {
        if (in_.get() != '>') fail(t.line, cat("'/' inside <", t.name, "> is not followed by '>'"));
        t.empty = true;
        break;
      }
      if (t.closing) fail(t.line, cat("</", t.name, "> holds more than its name"));
      if (std::strchr("=<\"'", c))
        fail(t.line,
             cat("'", static_cast<char>(c), "' in <", t.name, "> where an attribute name should be"));
      std::string key(1, static_cast<char>(c));
      key += word(t);
      in_.skip_space();
      if (in_.get() != '=') fail(t.line, cat("attribute '", key, "' of <", t.name, "> has no '=value'"));
      in_.skip_space();
      int quote = in_.get();
      if (quote != '"' && quote != '\'')
        fail(t.line, cat("the value of ", key, " in <", t.name, "> is not quoted"));
      std::string value;
      for (int v; (v = in_.get()) != quote;) {
        if (v < 0) truncated(t.line, cat("the <", t.name, "> tag"));
        if (value.size() > (1 << 20))
          fail(t.line, cat("attribute ", key, " of <", t.name, "> is too long"));
        value.push_back(static_cast<char>(v));
      }
      if (t.find(key))
        fail(t.line, cat("attribute ", key, " appears twice in <", t.name, ">: not well-formed XML"));
      t.attributes.emplace_back(std::move(key), unescape(value, t.line));
    }
    t.end = in_.offset();
    return t;
  }
}

std::string XmlScanner::word(const Tag& t) {
  std::string w;
  for (int c; (c = in_.peek()) >= 0 && !std::strchr(" \t\r\n/>=<", c);) {
    if (w.size() > 256) fail(t.line, "an element or attribute name is too long: not a VTK XML file");
    w.push_back(static_cast<char>(in_.get()));
  }
  return w;
}

// Character and entity references in an attribute value.
std::string XmlScanner::unescape(const std::string& s, int line) const {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '&') {
      out.push_back(s[i]);
      continue;
    }
    std::size_t semi = s.find(';', i);
    if (semi == std::string::npos) fail(line, cat("'&' without ';' in attribute value '", s, "'"));
    std::string ref = s.substr(i + 1, semi - i - 1);
    if (ref == "lt")
      out += '<';
    else if (ref == "gt")
      out += '>';
    else if (ref == "amp")
      out += '&';
    else if (ref == "quot")
      out += '"';
    else if (ref == "apos")
      out += '\'';
    else if (ref.size() > 1 && ref[0] == '#') {
      bool hex = ref[1] == 'x' || ref[1] == 'X';
      uint32_t code = 0;
      auto [p, ec] =
          std::from_chars(ref.data() + (hex ? 2 : 1), ref.data() + ref.size(), code, hex ? 16 : 10);
      if (ec != std::errc() || p != ref.data() + ref.size() || code > 0x10FFFF)
        fail(line, cat("bad character reference '&", ref, ";'"));
      if (code < 0x80) {
        out += static_cast<char>(code);
      } else if (code < 0x800) {
        out += static_cast<char>(0xC0 | (code >> 6));
        out += static_cast<char>(0x80 | (code & 0x3F));
      } else if (code < 0x10000) {
        out += static_cast<char>(0xE0 | (code >> 12));
        out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
        out += static_cast<char>(0x80 | (code & 0x3F));
      } else {
        out += static_cast<char>(0xF0 | (code >> 18));
        out += static_cast<char>(0x80 | ((code >> 12) & 0x3F));
        out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
        out += static_cast<char>(0x80 | (code & 0x3F));
      }
    } else {
      fail(line, cat("unknown entity '&", ref, ";'"));
    }
    i = semi;
  }
  return out;
}

}  // namespace scrim::volume::vti
