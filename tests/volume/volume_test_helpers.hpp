// Helpers shared by the volume tests: the message of an expected scrim::Error, a text check,
// and gzip compression in memory (for test files).
#pragma once

#include <gtest/gtest.h>
#include <zlib.h>

#include <exception>
#include <string>

#include "scrim/base/error.hpp"

namespace scrim::testing {

// The message of the scrim::Error that f() throws; a failure if it throws nothing or another type.
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const scrim::Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw a non-scrim::Error: " << e.what();
    return "";
  }
  ADD_FAILURE() << "threw nothing";
  return "";
}

inline ::testing::AssertionResult HasText(const char* message_expr, const char* text_expr,
                                          const std::string& message, const std::string& text) {
  if (message.find(text) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << message_expr << " (\"" << message << "\") does not contain "
                                       << text_expr;
}

// gzip-compressed bytes in memory (one member).
inline std::string gzip_bytes(const std::string& bytes) {
  z_stream z{};
  EXPECT_EQ(deflateInit2(&z, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY), Z_OK);
  std::string out(deflateBound(&z, bytes.size()) + 64, '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
  z.avail_in = static_cast<uInt>(bytes.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  EXPECT_EQ(deflate(&z, Z_FINISH), Z_STREAM_END);
  out.resize(z.total_out);
  deflateEnd(&z);
  return out;
}

}  // namespace scrim::testing
