// Output files appear only when complete (AtomicFile), and scrim refuses to write over an input.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include "scrim/base/error.hpp"
#include "scrim/base/files.hpp"
#include "test_support.hpp"

namespace scrim {
namespace {

TEST(AtomicFile, AppearsOnlyOnCommit) {
  testing::TempDir dir;
  {
    AtomicFile f(dir / "out.txt");
    f.write("hello", 5);
    EXPECT_FALSE(std::filesystem::exists(dir / "out.txt"));
    f.commit();
  }
  EXPECT_EQ(testing::read_file(dir / "out.txt"), "hello");
  {
    AtomicFile f(dir / "abandoned.txt");
    f.write("x", 1);
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "abandoned.txt"));
  // Only out.txt remains: no temporary files left behind.
  int count = 0;
  for (auto& e : std::filesystem::directory_iterator(dir.path())) (void)e, ++count;
  EXPECT_EQ(count, 1);
}

TEST(AtomicFile, NamesTheProblemWithTheOutputPath) {
  testing::TempDir dir;
  try {
    AtomicFile f(dir / "missing" / "out.png");
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("does not exist"));
  }
  EXPECT_THROW(AtomicFile f(dir.path()), Error);
}

TEST(Files, RefusesToOverwriteAnInput) {
  testing::TempDir dir;
  testing::write_file(dir / "in.raw", "data");
  EXPECT_THROW(refuse_overwriting_inputs(dir / "in.raw", {dir / "in.raw"}), Error);
  EXPECT_THROW(refuse_overwriting_inputs(dir / "." / "in.raw", {dir / "in.raw"}), Error);
  EXPECT_NO_THROW(refuse_overwriting_inputs(dir / "out.png", {dir / "in.raw"}));
}

}  // namespace
}  // namespace scrim
