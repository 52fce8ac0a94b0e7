// Output files appear only when complete (AtomicFile) and a signal leaves no temporary behind;
// outputs are checked before any work, and scrim refuses to write over an input.
#include <gtest/gtest.h>
#include <gmock/gmock.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>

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

TEST(Files, ChecksOutputsBeforeAnyWork) {
  testing::TempDir dir;
  testing::write_file(dir / "in.raw", "data");
  testing::write_file(dir / "file", "x");
  auto message = [&](const std::vector<NamedPath>& outputs) {
    try {
      check_outputs(outputs, {dir / "in.raw"});
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(message({{"output", dir / "a.png"}, {"--timings", dir / "t.json"}, {"--trace", ""}}), "");
  EXPECT_THAT(message({{"output", dir / "a.png"}, {"--timings", dir / "." / "a.png"}}),
              ::testing::HasSubstr("--timings and --output name the same file"));
  EXPECT_THAT(message({{"--trace", dir / "in.raw"}}), ::testing::HasSubstr("--trace '"));
  EXPECT_THAT(message({{"--trace", dir / "in.raw"}}), ::testing::HasSubstr("scrim never overwrites its inputs"));
  EXPECT_THAT(message({{"output", dir / "file" / "a.png"}}), ::testing::HasSubstr("is a file, not a directory"));
  EXPECT_THAT(message({{"output", dir / "missing" / "a.png"}}), ::testing::HasSubstr("does not exist"));
  ASSERT_EQ(::mkfifo((dir / "fifo.png").c_str(), 0600), 0);
  EXPECT_THAT(message({{"output", dir / "fifo.png"}}), ::testing::HasSubstr("is not a regular file"));
}

// A signal that ends the process removes the temporaries of live AtomicFiles and
// ScratchDirectories (and the process still ends by that signal).
TEST(AtomicFile, ASignalRemovesItsTemporary) {
  testing::TempDir dir;
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    remove_temporaries_on_signals();
    AtomicFile file(dir / "out.png");
    file.write("partial", 7);
    std::filesystem::create_directory(dir / "scratch");
    testing::write_file(dir / "scratch" / "frame_0000.png", "frame");
    ScratchDirectory scratch(dir / "scratch");
    ::raise(SIGTERM);
    ::_exit(0);  // not reached
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM);
  int left = 0;
  for (auto& e : std::filesystem::directory_iterator(dir.path())) (void)e, ++left;
  EXPECT_EQ(left, 0);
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
