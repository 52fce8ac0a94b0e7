// The C API (scrim.h) under mpirun: a distributed render equals the one-process render of the
// whole field; several blocks and strided blocks give the same image; every error path returns
// its code and message on every rank; renderers on several communicators at once; a thousand
// create/render/destroy cycles (the asan preset runs this program under LeakSanitizer).
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "c_api_support.hpp"
#include "scrim.h"

namespace {

// The whole field rendered by this process alone.
std::vector<float> reference() {
  std::vector<float> whole = slab(0, NZ);
  scrim_renderer* r = make(MPI_COMM_SELF);
  const int64_t offset[3] = {0, 0, 0}, shape[3] = {NX, NY, NZ};
  EXPECT_EQ(scrim_add_block(r, whole.data(), SCRIM_FLOAT32, offset, shape), SCRIM_OK);
  std::vector<float> image = render(r, MPI_COMM_SELF);
  scrim_destroy(r);
  return image;
}

float max_difference(const std::vector<float>& a, const std::vector<float>& b) {
  EXPECT_EQ(a.size(), b.size());
  float d = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

float max_value(const std::vector<float>& a) { return a.empty() ? 0 : *std::max_element(a.begin(), a.end()); }

TEST(CApi, DistributedRenderEqualsTheOneProcessRender) {
  Slab s = my_slab(MPI_COMM_WORLD);
  scrim_renderer* r = make(MPI_COMM_WORLD);
  const int64_t offset[3] = {0, 0, s.z0}, shape[3] = {NX, NY, s.z1 - s.z0};
  ASSERT_EQ(scrim_add_block(r, s.voxels.data(), SCRIM_FLOAT32, offset, shape), SCRIM_OK);
  std::vector<float> image = render(r, MPI_COMM_WORLD);
  EXPECT_EQ(scrim_destroy(r), SCRIM_OK);
  if (rank_of(MPI_COMM_WORLD) == 0) {
    const std::vector<float> expected = reference();
    EXPECT_GT(max_value(expected), 0.1f);  // something is drawn
    EXPECT_LE(max_difference(image, expected), 1e-5f);
  }
}

TEST(CApi, TilingBlocksAndStridedBlocksGiveTheSameImage) {
  Slab s = my_slab(MPI_COMM_WORLD);
  // Two blocks that tile this rank's slab (split in y), and the same slab inside an array with
  // one ghost cell on every side.
  const int64_t ny0 = NY / 3;
  std::vector<float> lower(s.voxels.begin(), s.voxels.end()), upper;
  std::vector<float> a, b;
  for (int64_t z = s.z0; z < s.z1; ++z)
    for (int64_t y = 0; y < NY; ++y)
      for (int64_t x = 0; x < NX; ++x) (y < ny0 ? a : b).push_back(field(x, y, z));
  const int64_t mx = NX + 2, my = NY + 2, mz = s.z1 - s.z0 + 2;
  std::vector<float> ghosted(static_cast<std::size_t>(mx * my * mz), -100.0f);
  for (int64_t z = 0; z < s.z1 - s.z0; ++z)
    for (int64_t y = 0; y < NY; ++y)
      for (int64_t x = 0; x < NX; ++x) ghosted[((z + 1) * my + y + 1) * mx + x + 1] = field(x, y, s.z0 + z);

  scrim_renderer* r = make(MPI_COMM_WORLD);
  const int64_t off_a[3] = {0, 0, s.z0}, shape_a[3] = {NX, ny0, s.z1 - s.z0};
  const int64_t off_b[3] = {0, ny0, s.z0}, shape_b[3] = {NX, NY - ny0, s.z1 - s.z0};
  ASSERT_EQ(scrim_add_block(r, a.data(), SCRIM_FLOAT32, off_a, shape_a), SCRIM_OK);
  ASSERT_EQ(scrim_add_block(r, b.data(), SCRIM_FLOAT32, off_b, shape_b), SCRIM_OK);
  const std::vector<float> tiled = render(r, MPI_COMM_WORLD);
  ASSERT_EQ(scrim_clear_blocks(r), SCRIM_OK);
  const int64_t off[3] = {0, 0, s.z0}, shape[3] = {NX, NY, s.z1 - s.z0};
  ASSERT_EQ(scrim_add_block_strided(r, ghosted.data() + (my + 1) * mx + 1, SCRIM_FLOAT32, off, shape, mx, mx * my),
            SCRIM_OK);
  const std::vector<float> strided = render(r, MPI_COMM_WORLD);
  scrim_destroy(r);
  if (rank_of(MPI_COMM_WORLD) == 0) {
    const std::vector<float> expected = reference();
    EXPECT_LE(max_difference(tiled, expected), 1e-5f);
    EXPECT_LE(max_difference(strided, expected), 1e-5f);
  }
}

// Each rank's two slabs of 2P, r and 2P − 1 − r: disjoint and, on every rank but the middle
// ones, not a box together, so the blocks render in place (issue 37's render_blocks), every rank.
TEST(CApi, BlocksThatAreNotABoxTogetherRenderInPlace) {
  const int r = rank_of(MPI_COMM_WORLD), p = size_of(MPI_COMM_WORLD);
  std::vector<std::vector<float>> voxels;
  scrim_renderer* renderer = make(MPI_COMM_WORLD);
  for (const int i : {r, 2 * p - 1 - r}) {
    const int64_t z0 = NZ * i / (2 * p), z1 = NZ * (i + 1) / (2 * p);
    voxels.push_back(slab(z0, z1));
    const int64_t offset[3] = {0, 0, z0}, shape[3] = {NX, NY, z1 - z0};
    ASSERT_EQ(scrim_add_block(renderer, voxels.back().data(), SCRIM_FLOAT32, offset, shape), SCRIM_OK);
  }
  const std::vector<float> image = render(renderer, MPI_COMM_WORLD);
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "scrim_c_api_in_place.npy";
  if (r == 0) std::filesystem::remove(file);
  EXPECT_EQ(scrim_render_to_file(renderer, file.c_str()), SCRIM_OK) << scrim_last_error();
  scrim_destroy(renderer);
  if (r == 0) {
    const std::vector<float> expected = reference();
    EXPECT_GT(max_value(expected), 0.1f);
    EXPECT_LE(max_difference(image, expected), 1e-5f);
    EXPECT_TRUE(std::filesystem::exists(file));  // written by the display rank
    std::filesystem::remove(file);
  }
}

TEST(CApi, EveryLocalErrorReturnsItsCodeAndMessage) {
  scrim_renderer* r = nullptr;
  expect_error(scrim_create(MPI_COMM_WORLD, nullptr), SCRIM_ERROR_ARGUMENT, "out");
  expect_error(scrim_create(MPI_COMM_NULL, &r), SCRIM_ERROR_ARGUMENT, "MPI_COMM_NULL");
  EXPECT_EQ(r, nullptr);
  expect_error(scrim_set_grid(nullptr, nullptr, nullptr, nullptr), SCRIM_ERROR_ARGUMENT, "NULL");
  EXPECT_EQ(scrim_destroy(nullptr), SCRIM_OK);
  EXPECT_STREQ(scrim_last_error(), "");

  r = make(MPI_COMM_WORLD);
  const int64_t bad_dims[3] = {NX, 0, NZ};
  expect_error(scrim_set_grid(r, bad_dims, nullptr, nullptr), SCRIM_ERROR_ARGUMENT, "at least one voxel");
  expect_error(scrim_set_grid(r, nullptr, nullptr, nullptr), SCRIM_ERROR_ARGUMENT, "dims");
  const double bad_spacing[3] = {1, -1, 1};
  const int64_t dims[3] = {NX, NY, NZ};
  expect_error(scrim_set_grid(r, dims, bad_spacing, nullptr), SCRIM_ERROR_ARGUMENT, "positive");
  float voxel = 0;
  const int64_t offset[3] = {0, 0, 0}, shape[3] = {1, 1, 1}, negative[3] = {1, -1, 1};
  expect_error(scrim_add_block(r, &voxel, 99, offset, shape), SCRIM_ERROR_ARGUMENT,
               "unknown voxel type");
  expect_error(scrim_add_block(r, nullptr, SCRIM_FLOAT32, offset, shape), SCRIM_ERROR_ARGUMENT, "null");
  expect_error(scrim_add_block(r, &voxel, SCRIM_FLOAT32, offset, negative), SCRIM_ERROR_ARGUMENT, "negative");
  expect_error(scrim_add_block(r, &voxel, SCRIM_FLOAT32, nullptr, shape), SCRIM_ERROR_ARGUMENT, "offset");
  const int64_t wide[3] = {4, 4, 4};
  expect_error(scrim_add_block_strided(r, &voxel, SCRIM_FLOAT32, offset, wide, 2, 0), SCRIM_ERROR_ARGUMENT, "stride");
  expect_error(scrim_set_option(r, "no-such-option", "1"), SCRIM_ERROR_INPUT, "no-such-option");
  expect_error(scrim_set_option(r, "azimuth", "sideways"), SCRIM_ERROR_INPUT, "azimuth");
  expect_error(scrim_set_option(r, "output", "x.png"), SCRIM_ERROR_ARGUMENT, "scrim_render_to_file");
  expect_error(scrim_set_option(r, "spacing", "1,1,1"), SCRIM_ERROR_ARGUMENT, "scrim_set_grid");
  expect_error(scrim_set_option(r, nullptr, nullptr), SCRIM_ERROR_ARGUMENT, "name");
  expect_error(scrim_set_option(r, "size", "12 by 12"), SCRIM_ERROR_INPUT, "size");
  expect_error(scrim_set_image_size(r, 0, 10), SCRIM_ERROR_ARGUMENT, "at least 1");
  expect_error(scrim_set_transfer_function(r, nullptr, 0, 1), SCRIM_ERROR_ARGUMENT, "preset");
  expect_error(scrim_set_transfer_function(r, "", 0, 1), SCRIM_ERROR_ARGUMENT, "empty");
  expect_error(scrim_set_transfer_function(r, "Viridis (matplotlib)", 2, 1), SCRIM_ERROR_ARGUMENT, "lo must not");
  const double one_point[4] = {0, 1, 1, 1}, off_colour[8] = {0, 1, 1, 1, 1, 2, 0, 0};
  expect_error(scrim_set_transfer_function_points(r, one_point, 1, nullptr, 0), SCRIM_ERROR_ARGUMENT, "two points");
  expect_error(scrim_set_transfer_function_points(r, off_colour, 2, nullptr, 0), SCRIM_ERROR_ARGUMENT, "[0, 1]");
  expect_error(scrim_set_transfer_function_points(r, nullptr, 2, nullptr, 0), SCRIM_ERROR_ARGUMENT, "colour points");
  expect_error(scrim_set_transfer_function_points(r, off_colour, -1, nullptr, 0), SCRIM_ERROR_ARGUMENT, "negative");
  const double eye[3] = {0, 0, 50};
  expect_error(scrim_set_look_at(r, eye, nullptr, nullptr, 30), SCRIM_ERROR_ARGUMENT, "at");
  expect_error(scrim_set_time_step(r, -1, 0), SCRIM_ERROR_ARGUMENT, "negative");
  expect_error(scrim_render_to_file(r, nullptr), SCRIM_ERROR_ARGUMENT, "path");
  expect_error(scrim_render_to_file(r, ""), SCRIM_ERROR_ARGUMENT, "empty");
  int w = 0, h = 0;
  expect_error(scrim_get_image_size(r, &w, nullptr), SCRIM_ERROR_ARGUMENT, "height");
  ASSERT_EQ(scrim_get_image_size(r, &w, &h), SCRIM_OK);
  EXPECT_EQ(w, W);
  EXPECT_EQ(h, H);
  EXPECT_STREQ(scrim_status_name(SCRIM_ERROR_UNSUPPORTED), "SCRIM_ERROR_UNSUPPORTED");
  scrim_destroy(r);
}

TEST(CApi, EveryRenderErrorReturnsTheSameCodeOnEveryRank) {
  const int rank = rank_of(MPI_COMM_WORLD), P = size_of(MPI_COMM_WORLD);
  Slab s = my_slab(MPI_COMM_WORLD);
  const int64_t offset[3] = {0, 0, s.z0}, shape[3] = {NX, NY, s.z1 - s.z0};
  std::vector<float> image(W * H * 4);
  {  // No grid, then no blocks.
    scrim_renderer* r = nullptr;
    ASSERT_EQ(scrim_create(MPI_COMM_WORLD, &r), SCRIM_OK);
    ASSERT_EQ(scrim_set_image_size(r, W, H), SCRIM_OK);
    expect_error(scrim_render(r, image.data(), image.size()), SCRIM_ERROR_INPUT, "set_grid");
    const int64_t dims[3] = {NX, NY, NZ};
    scrim_set_grid(r, dims, nullptr, nullptr);
    expect_error(scrim_render(r, image.data(), image.size()), SCRIM_ERROR_INPUT, "add_block");
    scrim_destroy(r);
  }
  scrim_renderer* r = make(MPI_COMM_WORLD);
  // The blocks leave a hole (every rank but rank 0 drops its slab's last plane; alone, rank 0 does).
  const int64_t short_shape[3] = {NX, NY, s.z1 - s.z0 - 1};
  ASSERT_EQ(scrim_add_block(r, s.voxels.data(), SCRIM_FLOAT32, offset, (rank > 0 || P == 1) ? short_shape : shape),
            SCRIM_OK);
  expect_error(scrim_render(r, image.data(), image.size()), SCRIM_ERROR_INPUT, "cover");
  // One rank's block reaches outside the grid.
  scrim_clear_blocks(r);
  const int64_t outside[3] = {0, 0, s.z0 + 1};
  ASSERT_EQ(scrim_add_block(r, s.voxels.data(), SCRIM_FLOAT32, rank == P - 1 ? outside : offset, shape), SCRIM_OK);
  expect_error(scrim_render(r, image.data(), image.size()), SCRIM_ERROR_INPUT, "outside the grid");
  if (P > 1) {
    EXPECT_NE(std::string(scrim_last_error()).find("rank " + std::to_string(P - 1)), std::string::npos);
  }
  // Two blocks on a rank that do not tile a box.
  scrim_clear_blocks(r);
  ASSERT_EQ(scrim_add_block(r, s.voxels.data(), SCRIM_FLOAT32, offset, shape), SCRIM_OK);
  if (rank == 0) {
    const int64_t corner[3] = {0, 0, 0}, one[3] = {1, 1, 1};
    ASSERT_EQ(scrim_add_block(r, s.voxels.data(), SCRIM_FLOAT32, corner, one), SCRIM_OK);
  }
  expect_error(scrim_render(r, image.data(), image.size()), SCRIM_ERROR_UNSUPPORTED, "tile one box");
  scrim_clear_blocks(r);
  ASSERT_EQ(scrim_add_block(r, s.voxels.data(), SCRIM_FLOAT32, offset, shape), SCRIM_OK);
  // Rank 0's buffer is too small (checked before rendering); other ranks' buffers do not matter.
  expect_error(scrim_render(r, image.data(), rank == 0 ? 10 : 0), SCRIM_ERROR_ARGUMENT, "needs");
  // A preset that does not exist; an output that cannot be written; an unknown image format.
  ASSERT_EQ(scrim_set_transfer_function(r, "No Such Preset", 0, 1), SCRIM_OK);
  expect_error(scrim_render(r, image.data(), image.size()), SCRIM_ERROR_INPUT, "No Such Preset");
  ASSERT_EQ(scrim_set_transfer_function(r, "Viridis (matplotlib)", 0, 1), SCRIM_OK);
  expect_error(scrim_render_to_file(r, "/no/such/folder/frame.png"), SCRIM_ERROR_INPUT, "/no/such/folder");
  expect_error(scrim_render_to_file(r, "frame.tiff"), SCRIM_ERROR_INPUT, "extension");
  // And the renderer still renders afterwards.
  EXPECT_EQ(scrim_render(r, image.data(), image.size()), SCRIM_OK) << scrim_last_error();
  scrim_destroy(r);
}

TEST(CApi, TimeStepNamesTheFileAndPointsSetTheTransferFunction) {
  Slab s = my_slab(MPI_COMM_WORLD);
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "scrim-c-api-test";
  if (rank_of(MPI_COMM_WORLD) == 0) std::filesystem::create_directories(dir);
  MPI_Barrier(MPI_COMM_WORLD);
  scrim_renderer* r = make(MPI_COMM_WORLD);
  const int64_t offset[3] = {0, 0, s.z0}, shape[3] = {NX, NY, s.z1 - s.z0};
  ASSERT_EQ(scrim_add_block(r, s.voxels.data(), SCRIM_FLOAT32, offset, shape), SCRIM_OK);
  const double rgb[8] = {0, 1, 0, 0, 1, 1, 0, 0}, opacity[4] = {0, 0, 1, 1};  // red only
  ASSERT_EQ(scrim_set_transfer_function_points(r, rgb, 2, opacity, 2), SCRIM_OK) << scrim_last_error();
  ASSERT_EQ(scrim_set_time_step(r, 7, 0.7), SCRIM_OK);
  const std::string pattern = (dir / "frame_{step}.npy").string();
  ASSERT_EQ(scrim_render_to_file(r, pattern.c_str()), SCRIM_OK) << scrim_last_error();
  std::vector<float> image = render(r, MPI_COMM_WORLD);
  scrim_destroy(r);
  if (rank_of(MPI_COMM_WORLD) == 0) {
    EXPECT_TRUE(std::filesystem::exists(dir / "frame_000007.npy"));
    float red = 0, other = 0;
    for (std::size_t i = 0; i < image.size(); i += 4) {
      red = std::max(red, image[i]);
      other = std::max({other, image[i + 1], image[i + 2]});
    }
    EXPECT_GT(red, 0.1f);
    EXPECT_EQ(other, 0.0f);
    std::filesystem::remove_all(dir);
  }
}

TEST(CApi, RenderersOnSeveralCommunicatorsAtOnce) {
  const int rank = rank_of(MPI_COMM_WORLD);
  // Each half of the ranks renders the field on its own communicator, at the same time.
  MPI_Comm half;
  MPI_Comm_split(MPI_COMM_WORLD, rank % 2, rank, &half);
  // Two renderers on the same ranks, used in turn (each has its own duplicate of world).
  scrim_renderer* a = make(half);
  scrim_renderer* b = make(MPI_COMM_WORLD);
  Slab sa = my_slab(half), sb = my_slab(MPI_COMM_WORLD);
  const int64_t off_a[3] = {0, 0, sa.z0}, shape_a[3] = {NX, NY, sa.z1 - sa.z0};
  const int64_t off_b[3] = {0, 0, sb.z0}, shape_b[3] = {NX, NY, sb.z1 - sb.z0};
  ASSERT_EQ(scrim_add_block(a, sa.voxels.data(), SCRIM_FLOAT32, off_a, shape_a), SCRIM_OK);
  ASSERT_EQ(scrim_add_block(b, sb.voxels.data(), SCRIM_FLOAT32, off_b, shape_b), SCRIM_OK);
  const std::vector<float> first_a = render(a, half);
  const std::vector<float> first_b = render(b, MPI_COMM_WORLD);
  const std::vector<float> second_a = render(a, half);
  scrim_destroy(a);
  scrim_destroy(b);
  MPI_Comm_free(&half);
  if (rank_of(MPI_COMM_WORLD) == 0 || rank == 1) {
    const std::vector<float> expected = reference();
    EXPECT_LE(max_difference(first_a, expected), 1e-5f);  // rank 0 and rank 1 lead the halves
    EXPECT_LE(max_difference(second_a, expected), 1e-5f);
    if (rank == 0) {
      EXPECT_LE(max_difference(first_b, expected), 1e-5f);
    }
  }
}

// A thousand cycles on one rank (the ctest entry np1; ASan's leak check at exit); on more ranks,
// fewer, for the distributed paths' leaks, within the suite's time.
TEST(CApi, AThousandCreateRenderDestroyCycles) {
  Slab s = my_slab(MPI_COMM_WORLD);
  const int64_t offset[3] = {0, 0, s.z0}, shape[3] = {NX, NY, s.z1 - s.z0}, dims[3] = {NX, NY, NZ};
  std::vector<float> image(4 * 4 * 4);
  int failures = 0;
  const int cycles = size_of(MPI_COMM_WORLD) == 1 ? 1000 : 50;
  for (int cycle = 0; cycle < cycles; ++cycle) {
    scrim_renderer* r = nullptr;
    failures += scrim_create(MPI_COMM_WORLD, &r) != SCRIM_OK;
    failures += scrim_set_grid(r, dims, nullptr, nullptr) != SCRIM_OK;
    failures += scrim_set_image_size(r, 4, 4) != SCRIM_OK;
    failures += scrim_add_block(r, s.voxels.data(), SCRIM_FLOAT32, offset, shape) != SCRIM_OK;
    if (cycle % 100 == 0) failures += scrim_render(r, image.data(), 3) != SCRIM_ERROR_ARGUMENT;  // an error path too
    failures += scrim_render(r, image.data(), image.size()) != SCRIM_OK;
    failures += scrim_destroy(r) != SCRIM_OK;
  }
  EXPECT_EQ(failures, 0) << scrim_last_error();
}

}  // namespace
