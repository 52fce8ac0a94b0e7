// What the C API's tests share: a small field (NX·NY·NZ, a Gaussian with ripples), its z slabs
// over a communicator, a renderer with the settings every render there shares, and the check of
// an error's code and message on every rank.
#pragma once

#include <gtest/gtest.h>
#include <mpi.h>

#include <cmath>
#include <string>
#include <vector>

#include "scrim.h"


constexpr int64_t NX = 20, NY = 18, NZ = 16;
constexpr int W = 24, H = 20;

inline float field(int64_t x, int64_t y, int64_t z) {
  const double dx = x - NX / 2.0, dy = y - NY / 2.0, dz = z - NZ / 2.0;
  return static_cast<float>(std::exp(-(dx * dx + dy * dy + dz * dz) / 40.0) + 0.05 * std::sin(x * 0.7));
}

// The voxels of z in [z0, z1) (x fastest).
inline std::vector<float> slab(int64_t z0, int64_t z1) {
  std::vector<float> v;
  for (int64_t z = z0; z < z1; ++z)
    for (int64_t y = 0; y < NY; ++y)
      for (int64_t x = 0; x < NX; ++x) v.push_back(field(x, y, z));
  return v;
}

inline int rank_of(MPI_Comm c) {
  int r = 0;
  MPI_Comm_rank(c, &r);
  return r;
}
inline int size_of(MPI_Comm c) {
  int s = 0;
  MPI_Comm_size(c, &s);
  return s;
}

// A renderer on `comm` with the settings every render here shares.
inline scrim_renderer* make(MPI_Comm comm) {
  scrim_renderer* r = nullptr;
  EXPECT_EQ(scrim_create(comm, &r), SCRIM_OK) << scrim_last_error();
  const int64_t dims[3] = {NX, NY, NZ};
  const double spacing[3] = {1, 1, 1.5};
  EXPECT_EQ(scrim_set_grid(r, dims, spacing, nullptr), SCRIM_OK) << scrim_last_error();
  EXPECT_EQ(scrim_set_image_size(r, W, H), SCRIM_OK);
  EXPECT_EQ(scrim_set_orbit_camera(r, 35, 25, 1.2), SCRIM_OK);
  EXPECT_EQ(scrim_set_transfer_function(r, "Viridis (matplotlib)", 0.0, 1.0), SCRIM_OK) << scrim_last_error();
  EXPECT_EQ(scrim_set_option(r, "exact", nullptr), SCRIM_OK) << scrim_last_error();
  return r;
}

// This rank's slab of a z decomposition over `comm`.
struct Slab {
  int64_t z0, z1;
  std::vector<float> voxels;
};
inline Slab my_slab(MPI_Comm comm) {
  const int r = rank_of(comm), p = size_of(comm);
  const int64_t z0 = NZ * r / p, z1 = NZ * (r + 1) / p;
  return {z0, z1, slab(z0, z1)};
}

inline std::vector<float> render(scrim_renderer* r, MPI_Comm comm) {
  std::vector<float> image(rank_of(comm) == 0 ? W * H * 4 : 0);
  EXPECT_EQ(scrim_render(r, image.data(), image.size()), SCRIM_OK) << scrim_last_error();
  return image;
}

// Checks that `status` is `code` with a message that names `words`, the same on every rank.
inline void expect_error(int status, int code, const std::string& words) {
  EXPECT_EQ(status, code) << scrim_status_name(status) << ": " << scrim_last_error();
  const std::string message = scrim_last_error();
  EXPECT_NE(message.find(words), std::string::npos) << "message: " << message;
  int mine = status, lowest = 0, highest = 0;
  MPI_Allreduce(&mine, &lowest, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  MPI_Allreduce(&mine, &highest, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  EXPECT_EQ(lowest, highest) << "the ranks returned different codes";
}

