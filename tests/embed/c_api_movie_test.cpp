// The C API's movies (scrim_movie_open / add_frame / close) under mpirun: a folder's frames are
// byte for byte what scrim_render_to_file writes for the same state; an MP4 is made; every error
// path (a bad path, an output that exists, calls out of order, a failed frame, a renderer
// destroyed with its movie open, ffmpeg missing on rank 0 alone) returns its code and message on
// every rank and leaves nothing behind.
#include <gtest/gtest.h>
#include <mpi.h>
#include <stdlib.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "c_api_support.hpp"
#include "scrim.h"

namespace {

namespace fs = std::filesystem;

// A new directory that every rank sees (made by rank 0), removed at the end.
class SharedDirectory {
 public:
  SharedDirectory() {
    std::string name = (fs::temp_directory_path() / "scrim-movie-test-XXXXXX").string();
    if (rank_of(MPI_COMM_WORLD) == 0 && !mkdtemp(name.data())) name.clear();
    int n = static_cast<int>(name.size());
    MPI_Bcast(&n, 1, MPI_INT, 0, MPI_COMM_WORLD);
    name.resize(static_cast<std::size_t>(n));
    MPI_Bcast(name.data(), n, MPI_CHAR, 0, MPI_COMM_WORLD);
    path_ = name;
  }
  ~SharedDirectory() {
    MPI_Barrier(MPI_COMM_WORLD);
    if (rank_of(MPI_COMM_WORLD) == 0) fs::remove_all(path_);
  }
  const fs::path& path() const { return path_; }
  // What the directory holds, by name (rank 0's view; the same file system here).
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(path_)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }

 private:
  fs::path path_;
};

std::string bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A renderer with this rank's slab.
struct Scene {
  Slab slab = my_slab(MPI_COMM_WORLD);
  scrim_renderer* r = make(MPI_COMM_WORLD);
  Scene() {
    const int64_t offset[3] = {0, 0, slab.z0}, shape[3] = {NX, NY, slab.z1 - slab.z0};
    EXPECT_EQ(scrim_add_block(r, slab.voxels.data(), SCRIM_FLOAT32, offset, shape), SCRIM_OK) << scrim_last_error();
  }
  ~Scene() { scrim_destroy(r); }
};

bool is_root() { return rank_of(MPI_COMM_WORLD) == 0; }

TEST(CApiMovie, AFoldersFramesAreWhatRenderToFileWrites) {
  SharedDirectory dir;
  Scene s;
  const std::string movie = (dir.path() / "frames").string();
  ASSERT_EQ(scrim_movie_open(s.r, movie.c_str(), 5), SCRIM_OK) << scrim_last_error();
  const double azimuths[3] = {0, 40, 80};
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(scrim_set_orbit_camera(s.r, azimuths[i], 25, 1.2), SCRIM_OK);
    ASSERT_EQ(scrim_movie_add_frame(s.r), SCRIM_OK) << scrim_last_error();
    const std::string single = (dir.path() / ("single_" + std::to_string(i) + ".png")).string();
    ASSERT_EQ(scrim_render_to_file(s.r, single.c_str()), SCRIM_OK) << scrim_last_error();
  }
  if (is_root()) {  // nothing of the movie before it is closed
    EXPECT_FALSE(fs::exists(movie));
  }
  ASSERT_EQ(scrim_movie_close(s.r), SCRIM_OK) << scrim_last_error();
  if (is_root()) {
    std::vector<std::string> frames;
    for (const auto& e : fs::directory_iterator(movie)) frames.push_back(e.path().filename().string());
    std::sort(frames.begin(), frames.end());
    EXPECT_EQ(frames, (std::vector<std::string>{"frame_0000.png", "frame_0001.png", "frame_0002.png"}));
    for (int i = 0; i < 3; ++i)
      EXPECT_EQ(bytes(fs::path(movie) / frames[static_cast<std::size_t>(i)]),
                bytes(dir.path() / ("single_" + std::to_string(i) + ".png")))
          << "frame " << i;
    EXPECT_NE(bytes(fs::path(movie) / frames[0]), bytes(fs::path(movie) / frames[1]));  // the camera moved
    EXPECT_EQ(dir.names(), (std::vector<std::string>{"frames", "single_0.png", "single_1.png", "single_2.png"}));
  }
  // An empty folder that exists is filled the same way.
  const std::string given = (dir.path() / "given").string();
  if (is_root()) fs::create_directory(given);
  MPI_Barrier(MPI_COMM_WORLD);
  ASSERT_EQ(scrim_movie_open(s.r, given.c_str(), 5), SCRIM_OK) << scrim_last_error();
  ASSERT_EQ(scrim_movie_add_frame(s.r), SCRIM_OK) << scrim_last_error();
  ASSERT_EQ(scrim_movie_close(s.r), SCRIM_OK) << scrim_last_error();
  if (is_root()) {
    EXPECT_TRUE(fs::exists(fs::path(given) / "frame_0000.png"));
  }
}

TEST(CApiMovie, AnMp4IsMadeAtClose) {
  SharedDirectory dir;
  Scene s;
  const std::string movie = (dir.path() / "field.mp4").string();
  ASSERT_EQ(scrim_movie_open(s.r, movie.c_str(), 10), SCRIM_OK) << scrim_last_error();
  for (int i = 0; i < 2; ++i) {
    ASSERT_EQ(scrim_set_time_step(s.r, i, i), SCRIM_OK);
    ASSERT_EQ(scrim_movie_add_frame(s.r), SCRIM_OK) << scrim_last_error();
  }
  ASSERT_EQ(scrim_movie_close(s.r), SCRIM_OK) << scrim_last_error();
  if (is_root()) {
    const std::string mp4 = bytes(movie);
    EXPECT_GT(mp4.size(), 100u);
    EXPECT_EQ(mp4.substr(4, 4), "ftyp");  // an ISO media file
    EXPECT_EQ(dir.names(), std::vector<std::string>{"field.mp4"});  // the scratch frames are gone
  }
}

TEST(CApiMovie, ABadPathOrAnOutputThatExistsIsRefusedOnEveryRank) {
  SharedDirectory dir;
  Scene s;
  expect_error(scrim_movie_open(nullptr, "m.mp4", 5), SCRIM_ERROR_ARGUMENT, "renderer");
  expect_error(scrim_movie_open(s.r, nullptr, 5), SCRIM_ERROR_ARGUMENT, "path");
  expect_error(scrim_movie_open(s.r, "", 5), SCRIM_ERROR_ARGUMENT, "empty");
  expect_error(scrim_movie_open(s.r, "m.mp4", 0), SCRIM_ERROR_ARGUMENT, "frame rate");
  expect_error(scrim_movie_open(s.r, "m_{step}.mp4", 5), SCRIM_ERROR_ARGUMENT, "{step}");
  expect_error(scrim_movie_open(s.r, "/no/such/folder/m.mp4", 5), SCRIM_ERROR_INPUT, "does not exist");
  expect_error(scrim_movie_open(s.r, "/no/such/folder/frames", 5), SCRIM_ERROR_INPUT, "does not exist");
  // What exists stays as it was: an MP4, a folder with a file in it, a file where a folder goes.
  const fs::path mp4 = dir.path() / "old.mp4", full = dir.path() / "full", file = dir.path() / "notes";
  if (is_root()) {
    std::ofstream(mp4) << "an earlier movie";
    fs::create_directory(full);
    std::ofstream(full / "keep.txt") << "mine";
    std::ofstream(file) << "mine";
  }
  MPI_Barrier(MPI_COMM_WORLD);
  expect_error(scrim_movie_open(s.r, mp4.c_str(), 5), SCRIM_ERROR_INPUT, "exists");
  expect_error(scrim_movie_open(s.r, full.c_str(), 5), SCRIM_ERROR_INPUT, "not empty");
  expect_error(scrim_movie_open(s.r, file.c_str(), 5), SCRIM_ERROR_INPUT, "a file of that name exists");
  if (is_root()) {
    EXPECT_EQ(bytes(mp4), "an earlier movie");
    EXPECT_EQ(dir.names(), (std::vector<std::string>{"full", "notes", "old.mp4"}));
  }
  // ffmpeg missing on rank 0 alone: every rank returns the code.
  const std::string path = getenv("PATH") ? getenv("PATH") : "";
  if (is_root()) setenv("PATH", "/nonexistent", 1);
  const std::string fresh = (dir.path() / "fresh.mp4").string();
  expect_error(scrim_movie_open(s.r, fresh.c_str(), 5), SCRIM_ERROR_INPUT, "ffmpeg");
  setenv("PATH", path.c_str(), 1);
  // The renderer is usable after all this.
  const std::string ok = (dir.path() / "ok").string();
  ASSERT_EQ(scrim_movie_open(s.r, ok.c_str(), 5), SCRIM_OK) << scrim_last_error();
  ASSERT_EQ(scrim_movie_add_frame(s.r), SCRIM_OK) << scrim_last_error();
  ASSERT_EQ(scrim_movie_close(s.r), SCRIM_OK) << scrim_last_error();
}

TEST(CApiMovie, CallsOutOfOrderAndFailedFramesReturnTheirCodes) {
  SharedDirectory dir;
  Scene s;
  expect_error(scrim_movie_add_frame(s.r), SCRIM_ERROR_ARGUMENT, "scrim_movie_open first");
  expect_error(scrim_movie_close(s.r), SCRIM_ERROR_ARGUMENT, "scrim_movie_open first");
  expect_error(scrim_movie_add_frame(nullptr), SCRIM_ERROR_ARGUMENT, "renderer");
  const std::string movie = (dir.path() / "m.mp4").string(), other = (dir.path() / "other").string();
  ASSERT_EQ(scrim_movie_open(s.r, movie.c_str(), 5), SCRIM_OK) << scrim_last_error();
  expect_error(scrim_movie_open(s.r, other.c_str(), 5), SCRIM_ERROR_ARGUMENT, "is open");
  // No frame yet: closing writes nothing, and the movie is closed.
  expect_error(scrim_movie_close(s.r), SCRIM_ERROR_INPUT, "no frames");
  expect_error(scrim_movie_add_frame(s.r), SCRIM_ERROR_ARGUMENT, "scrim_movie_open first");
  if (is_root()) {
    EXPECT_TRUE(dir.names().empty());
  }
  // A frame that fails (one rank's block outside the grid) is not added; the movie goes on.
  ASSERT_EQ(scrim_movie_open(s.r, other.c_str(), 5), SCRIM_OK) << scrim_last_error();
  ASSERT_EQ(scrim_movie_add_frame(s.r), SCRIM_OK) << scrim_last_error();
  scrim_clear_blocks(s.r);
  const int64_t outside[3] = {0, 0, NZ}, shape[3] = {NX, NY, s.slab.z1 - s.slab.z0};
  const int64_t offset[3] = {0, 0, s.slab.z0};
  ASSERT_EQ(scrim_add_block(s.r, s.slab.voxels.data(), SCRIM_FLOAT32, is_root() ? outside : offset, shape), SCRIM_OK);
  expect_error(scrim_movie_add_frame(s.r), SCRIM_ERROR_INPUT, "outside the grid");
  scrim_clear_blocks(s.r);
  ASSERT_EQ(scrim_add_block(s.r, s.slab.voxels.data(), SCRIM_FLOAT32, offset, shape), SCRIM_OK);
  ASSERT_EQ(scrim_movie_add_frame(s.r), SCRIM_OK) << scrim_last_error();
  ASSERT_EQ(scrim_movie_close(s.r), SCRIM_OK) << scrim_last_error();
  if (is_root()) {
    std::vector<std::string> frames;
    for (const auto& e : fs::directory_iterator(other)) frames.push_back(e.path().filename().string());
    std::sort(frames.begin(), frames.end());
    EXPECT_EQ(frames, (std::vector<std::string>{"frame_0000.png", "frame_0001.png"}));
  }
}

TEST(CApiMovie, DestroyingARendererWithItsMovieOpenDiscardsTheMovie) {
  SharedDirectory dir;
  Scene s;
  for (const char* name : {"open.mp4", "open-frames"}) {
    scrim_renderer* r = make(MPI_COMM_WORLD);
    const int64_t offset[3] = {0, 0, s.slab.z0}, shape[3] = {NX, NY, s.slab.z1 - s.slab.z0};
    ASSERT_EQ(scrim_add_block(r, s.slab.voxels.data(), SCRIM_FLOAT32, offset, shape), SCRIM_OK);
    const std::string movie = (dir.path() / name).string();
    ASSERT_EQ(scrim_movie_open(r, movie.c_str(), 5), SCRIM_OK) << scrim_last_error();
    ASSERT_EQ(scrim_movie_add_frame(r), SCRIM_OK) << scrim_last_error();
    if (is_root()) {
      EXPECT_EQ(dir.names().size(), 1u);  // the frames wait in a scratch directory
    }
    expect_error(scrim_destroy(r), SCRIM_ERROR_ARGUMENT, "discarded");
    MPI_Barrier(MPI_COMM_WORLD);
    if (is_root()) {
      EXPECT_TRUE(dir.names().empty()) << name;  // neither movie nor scratch stays
    }
  }
}

}  // namespace
