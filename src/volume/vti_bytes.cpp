// The .vti reader's raw and base64 byte decoders (vti_bytes.hpp).
#include "vti_bytes.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <string_view>

#include "scrim/base/error.hpp"

namespace scrim::volume::vti {

namespace {

// The value of each base64 digit; -1 for every other byte.
constexpr std::array<int, 256> kDigit = [] {
  std::array<int, 256> d{};
  d.fill(-1);
  for (int c = 0; c < 26; ++c)
    d[static_cast<std::size_t>('A' + c)] = c, d[static_cast<std::size_t>('a' + c)] = 26 + c;
  for (int c = 0; c < 10; ++c) d[static_cast<std::size_t>('0' + c)] = 52 + c;
  d['+'] = 62;
  d['/'] = 63;
  return d;
}();

}  // namespace

void RawBytes::read(uint64_t at, void* dst, std::size_t n) {
  const auto available = static_cast<uint64_t>(std::max<int64_t>(file_.size() - begin_, 0));
  if (at > available || n > available - at ||
      file_.read_some(begin_ + static_cast<int64_t>(at), dst, n) != n)
    throw Error(cat(file_.name(), ": the appended data of ", what_, " needs bytes up to ", at + n,
                    " past its offset, but the file ends ", available,
                    " bytes after it: the file is truncated"));
}

void Base64Bytes::read(uint64_t at, void* dst, std::size_t n) {
  SCRIM_CHECK_LE(pos_, at);
  unsigned char scratch[4096];
  while (pos_ < at) {
    auto step = static_cast<std::size_t>(std::min<uint64_t>(at - pos_, sizeof scratch));
    decode(scratch, step);
  }
  decode(static_cast<unsigned char*>(dst), n);
}

void Base64Bytes::decode(unsigned char* out, std::size_t n) {
  for (std::size_t i = 0; i < n;) {
    if (have_ == used_ && n - i >= 3) {  // fast path: whole groups of plain digits
      std::string_view w = in_.window();
      std::size_t groups = std::min((n - i) / 3, w.size() / 4), g = 0;
      for (; g < groups; ++g) {
        const auto* c = reinterpret_cast<const unsigned char*>(w.data() + 4 * g);
        int d0 = kDigit[c[0]], d1 = kDigit[c[1]], d2 = kDigit[c[2]], d3 = kDigit[c[3]];
        if ((d0 | d1 | d2 | d3) < 0) break;
        uint32_t v = (uint32_t(d0) << 18) | (uint32_t(d1) << 12) | (uint32_t(d2) << 6) | uint32_t(d3);
        out[i++] = static_cast<unsigned char>(v >> 16);
        out[i++] = static_cast<unsigned char>(v >> 8);
        out[i++] = static_cast<unsigned char>(v);
      }
      in_.advance(4 * g);
      pos_ += 3 * g;
      if (g > 0) continue;
    }
    if (have_ == used_) group();
    std::size_t k = std::min<std::size_t>(n - i, have_ - used_);
    std::memcpy(out + i, bytes_ + used_, k);
    used_ += k;
    i += k;
    pos_ += k;
  }
}

// Decodes the next 4-character group (1 to 3 bytes: a '=' ends one encoded run, and VTK writes
// a header and its data as two runs).
void Base64Bytes::group() {
  int v[4];
  int count = 0, pad = 0;
  while (count < 4) {
    int c = in_.peek();
    if (c < 0 || c == '<') {  // the end of the text (left unread, so that it ends every later group)
      if (count == 0 || count == 1)
        throw Error(cat(file_.name(), ": the base64 data of ", what_, " ends after ", pos_,
                        " bytes, before the bytes its header and the extent need: the file is truncated"));
      break;  // unpadded last group
    }
    in_.get();
    if (c == ' ' || c == '\n' || c == '\r' || c == '\t') continue;
    int d = c == '=' ? 0 : kDigit[static_cast<std::size_t>(c)];
    if (d < 0 || (c == '=' && count < 2) || (c != '=' && pad > 0))
      throw Error(cat(file_.name(), ":", in_.line(), ": '", static_cast<char>(c),
                      "' in the base64 data of ", what_, " is not base64: the data is corrupt"));
    pad += c == '=';
    v[count++] = d;
  }
  for (int i = count; i < 4; ++i) v[i] = 0, ++pad;
  uint32_t w = (uint32_t(v[0]) << 18) | (uint32_t(v[1]) << 12) | (uint32_t(v[2]) << 6) | uint32_t(v[3]);
  bytes_[0] = static_cast<unsigned char>(w >> 16);
  bytes_[1] = static_cast<unsigned char>(w >> 8);
  bytes_[2] = static_cast<unsigned char>(w);
  have_ = static_cast<std::size_t>(3 - pad);
  used_ = 0;
}

}  // namespace scrim::volume::vti
