// scrim::Error: a failure the user can act on. The message says what is wrong and how to fix it;
// the command line prints it as "scrim: error: <message>" and exits non-zero.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace scrim {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// Builds a message from streamable parts: throw Error(cat("holds ", n, " bytes")).
template <typename... Parts>
std::string cat(Parts&&... parts) {
  std::ostringstream out;
  (out << ... << std::forward<Parts>(parts));
  return out.str();
}

// A broken invariant inside scrim (a bug, not bad input). Thrown, never exit(): library code
// leaves the decision to stop to its caller.
class InternalError : public std::logic_error {
 public:
  explicit InternalError(const std::string& message) : std::logic_error(message) {}
};

}  // namespace scrim

#define SCRIM_CHECK(cond)                                                                   \
  do {                                                                                      \
    if (!(cond))                                                                            \
      throw ::scrim::InternalError(::scrim::cat(__FILE__, ":", __LINE__, ": check failed: " \
                                                #cond));                                    \
  } while (0)

// Prints both values, as pbrt's CHECK_EQ does, so that a failure explains itself.
#define SCRIM_CHECK_OP(a, op, b)                                                             \
  do {                                                                                       \
    const auto& scrim_a_ = (a);                                                              \
    const auto& scrim_b_ = (b);                                                              \
    if (!(scrim_a_ op scrim_b_))                                                             \
      throw ::scrim::InternalError(::scrim::cat(__FILE__, ":", __LINE__, ": check failed: " \
                                                #a " " #op " " #b " (", scrim_a_, " vs ",   \
                                                scrim_b_, ")"));                             \
  } while (0)

#define SCRIM_CHECK_EQ(a, b) SCRIM_CHECK_OP(a, ==, b)
#define SCRIM_CHECK_NE(a, b) SCRIM_CHECK_OP(a, !=, b)
#define SCRIM_CHECK_LT(a, b) SCRIM_CHECK_OP(a, <, b)
#define SCRIM_CHECK_LE(a, b) SCRIM_CHECK_OP(a, <=, b)
#define SCRIM_CHECK_GE(a, b) SCRIM_CHECK_OP(a, >=, b)
