// Number and list parsing accept what users type and name the option when they cannot.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include "scrim/base/error.hpp"
#include "scrim/base/memory.hpp"
#include "scrim/base/strings.hpp"

namespace scrim {
namespace {

using ::testing::HasSubstr;

TEST(Strings, ParseNumbers) {
  EXPECT_EQ(parse_double(" 2.5 ", "x"), 2.5);
  EXPECT_EQ(parse_integer("+42", "x"), 42);
  EXPECT_EQ(parse_doubles("1, 2,3", 3, "x"), (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(parse_doubles("1 2", 0, "x").size(), 2u);
  try {
    parse_doubles("1,2", 3, "--eye");
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("--eye: expected 3"));
  }
  EXPECT_THROW(parse_double("abc", "x"), Error);
  EXPECT_THROW(parse_integer("1.5", "x"), Error);
  EXPECT_THROW(parse_integer("", "x"), Error);
}

TEST(Strings, SplitTrimLower) {
  EXPECT_EQ(split("a,,b c", ", "), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(trim("  x y \t"), "x y");
  EXPECT_EQ(to_lower("AbC"), "abc");
  EXPECT_TRUE(starts_with_icase("NRRD0004", "nrrd"));
}

TEST(Memory, FormatsAndRefusesTooLargeRequests) {
  EXPECT_EQ(format_bytes(12), "12 bytes");
  EXPECT_EQ(format_bytes(1536), "1.5 KiB");
  EXPECT_EQ(format_bytes(uint64_t{3} << 30), "3.0 GiB");
  EXPECT_GT(available_memory_bytes(), uint64_t{1} << 20);
  try {
    require_memory(uint64_t{1} << 62, "a huge volume", "use mpirun");
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("a huge volume needs 4.0 EiB of memory"));
    EXPECT_THAT(e.what(), HasSubstr("use mpirun"));
  }
}

}  // namespace
}  // namespace scrim
