// Heat diffusion on an N³ grid, decomposed in pencils (a 2-D Cartesian grid of ranks over y and
// z, every rank holding all of x), rendered in situ with scrim's C++ API every few steps into a
// movie: an MP4, or a folder of PNG frames (scrim::Movie). Each rank hands scrim its interior in
// place (the array has a ghost layer: a strided block); with --dump DIR it also writes the field
// (float64 raw, x fastest) at each frame and the `scrim render` options of the frames into DIR,
// so that `scrim render` can render the same field from disk.
//
//   mpirun -np 4 heat_diffusion [--n 48] [--steps 60] [--every 20] [--movie heat.mp4|DIR] [--dump DIR]
#include <mpi.h>

#include <scrim/movie.hpp>
#include <scrim/renderer.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

struct Options {
  int n = 48, steps = 60, every = 20;
  std::string movie = "heat.mp4";
  std::string dump;  // a directory for the fields, or ""

};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
    if (a == "--n") o.n = std::stoi(next());
    else if (a == "--steps") o.steps = std::stoi(next());
    else if (a == "--every") o.every = std::stoi(next());
    else if (a == "--movie") o.movie = next();
    else if (a == "--dump") o.dump = next();
    else throw std::runtime_error("unknown argument " + a);
  }
  return o;
}

// This rank's pencil: all of x, a range of y and of z, with one ghost cell on every side.
struct Pencil {
  int n;
  int y0, y1, z0, z1;
  int mx, my, mz;  // the array's extents, ghosts included
  std::vector<double> u, next;
  double& at(std::vector<double>& v, int x, int y, int z) { return v[(static_cast<std::size_t>(z) * my + y) * mx + x]; }
};

void exchange_ghosts(Pencil& p, MPI_Comm cart) {
  // One plane of y (a strided vector) and one of z (contiguous) to each neighbour.
  MPI_Datatype y_plane, z_plane;
  MPI_Type_vector(p.mz, p.mx, p.mx * p.my, MPI_DOUBLE, &y_plane);
  MPI_Type_commit(&y_plane);
  MPI_Type_contiguous(p.mx * p.my, MPI_DOUBLE, &z_plane);
  MPI_Type_commit(&z_plane);
  int lo, hi;
  MPI_Cart_shift(cart, 0, 1, &lo, &hi);  // dimension 0: y
  MPI_Sendrecv(&p.at(p.u, 0, p.my - 2, 0), 1, y_plane, hi, 0, &p.at(p.u, 0, 0, 0), 1, y_plane, lo, 0, cart, MPI_STATUS_IGNORE);
  MPI_Sendrecv(&p.at(p.u, 0, 1, 0), 1, y_plane, lo, 1, &p.at(p.u, 0, p.my - 1, 0), 1, y_plane, hi, 1, cart, MPI_STATUS_IGNORE);
  MPI_Cart_shift(cart, 1, 1, &lo, &hi);  // dimension 1: z
  MPI_Sendrecv(&p.at(p.u, 0, 0, p.mz - 2), 1, z_plane, hi, 2, &p.at(p.u, 0, 0, 0), 1, z_plane, lo, 2, cart, MPI_STATUS_IGNORE);
  MPI_Sendrecv(&p.at(p.u, 0, 0, 1), 1, z_plane, lo, 3, &p.at(p.u, 0, 0, p.mz - 1), 1, z_plane, hi, 3, cart, MPI_STATUS_IGNORE);
  MPI_Type_free(&y_plane);
  MPI_Type_free(&z_plane);
}

// Explicit (FTCS) step of u_t = Δu; the grid's faces stay at 0.
void step(Pencil& p, double dt) {
  for (int z = 1; z < p.mz - 1; ++z)
    for (int y = 1; y < p.my - 1; ++y)
      for (int x = 1; x < p.mx - 1; ++x) {
        const double c = p.at(p.u, x, y, z);
        const double lap = p.at(p.u, x - 1, y, z) + p.at(p.u, x + 1, y, z) + p.at(p.u, x, y - 1, z) + p.at(p.u, x, y + 1, z) +
                           p.at(p.u, x, y, z - 1) + p.at(p.u, x, y, z + 1) - 6 * c;
        const int gy = p.y0 + y - 1, gz = p.z0 + z - 1, gx = x - 1;
        const bool face = gx == 0 || gy == 0 || gz == 0 || gx == p.n - 1 || gy == p.n - 1 || gz == p.n - 1;
        p.at(p.next, x, y, z) = face ? 0.0 : c + dt * lap;
      }
  std::swap(p.u, p.next);
}

// The field at a frame, as one raw file (MPI-IO, each rank its pencil).
void dump(Pencil& p, MPI_Comm cart, const std::string& path) {
  const int sizes[3] = {p.n, p.n, p.n};  // z, y, x (C order)
  const int sub[3] = {p.z1 - p.z0, p.y1 - p.y0, p.n}, start[3] = {p.z0, p.y0, 0};
  MPI_Datatype file_view, memory;
  MPI_Type_create_subarray(3, sizes, sub, start, MPI_ORDER_C, MPI_DOUBLE, &file_view);
  MPI_Type_commit(&file_view);
  const int msizes[3] = {p.mz, p.my, p.mx}, mstart[3] = {1, 1, 1};
  MPI_Type_create_subarray(3, msizes, sub, mstart, MPI_ORDER_C, MPI_DOUBLE, &memory);
  MPI_Type_commit(&memory);
  MPI_File f;
  MPI_File_open(cart, path.c_str(), MPI_MODE_CREATE | MPI_MODE_WRONLY, MPI_INFO_NULL, &f);
  MPI_File_set_size(f, 0);
  MPI_File_set_view(f, 0, MPI_DOUBLE, file_view, "native", MPI_INFO_NULL);
  MPI_File_write_all(f, p.u.data(), 1, memory, MPI_STATUS_IGNORE);
  MPI_File_close(&f);
  MPI_Type_free(&file_view);
  MPI_Type_free(&memory);
}

}  // namespace

int main(int argc, char** argv) {
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  int status = 0;
  try {
    const Options o = parse(argc, argv);
    int size, rank;
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    int dims[2] = {0, 0}, periods[2] = {0, 0}, coords[2];
    MPI_Dims_create(size, 2, dims);
    MPI_Comm cart;
    MPI_Cart_create(MPI_COMM_WORLD, 2, dims, periods, 0, &cart);
    MPI_Comm_rank(cart, &rank);
    MPI_Cart_coords(cart, rank, 2, coords);

    Pencil p;
    p.n = o.n;
    p.y0 = o.n * coords[0] / dims[0], p.y1 = o.n * (coords[0] + 1) / dims[0];
    p.z0 = o.n * coords[1] / dims[1], p.z1 = o.n * (coords[1] + 1) / dims[1];
    p.mx = o.n + 2, p.my = p.y1 - p.y0 + 2, p.mz = p.z1 - p.z0 + 2;
    p.u.assign(static_cast<std::size_t>(p.mx) * p.my * p.mz, 0.0);
    p.next = p.u;
    // Two hot spheres.
    for (int z = 1; z < p.mz - 1; ++z)
      for (int y = 1; y < p.my - 1; ++y)
        for (int x = 1; x < p.mx - 1; ++x) {
          const double gx = x - 1, gy = p.y0 + y - 1, gz = p.z0 + z - 1, r = o.n / 6.0;
          auto inside = [&](double cx, double cy, double cz) {
            return (gx - cx) * (gx - cx) + (gy - cy) * (gy - cy) + (gz - cz) * (gz - cz) < r * r;
          };
          if (inside(o.n * 0.35, o.n * 0.4, o.n * 0.5) || inside(o.n * 0.65, o.n * 0.6, o.n * 0.45)) p.at(p.u, x, y, z) = 1.0;
        }

    scrim::Renderer renderer(cart);
    renderer.set_grid({o.n, o.n, o.n});
    scrim::Block block;
    block.data = &p.at(p.u, 1, 1, 1);
    block.type = scrim::volume::ScalarType::Float64;
    block.offset = {0, p.y0, p.z0};
    block.shape = {o.n, p.y1 - p.y0, p.z1 - p.z0};
    block.row_stride = p.mx;
    block.slice_stride = static_cast<int64_t>(p.mx) * p.my;
    renderer.set_image_size(256, 256);
    renderer.set_orbit_camera(40, 25, 1.8);
    renderer.set_transfer_function("Black-Body Radiation", 0.0, 0.6);  // fixed: colours mean the same in every frame
    renderer.set_option("opacity", "ramp:0.05,0.9");
    renderer.set_option("exact");
    if (!o.dump.empty() && rank == 0) {
      std::filesystem::create_directories(o.dump);
      std::ofstream args(o.dump + "/render_args.txt");
      for (const std::string& a : renderer.arguments()) args << a << "\n";
    }
    MPI_Barrier(cart);
    scrim::Movie movie(renderer, o.movie, 5);  // checks the path before the first step

    for (int s = 0; s <= o.steps; ++s) {
      if (s % o.every == 0) {
        // The block points into the current array (step() swaps the buffers).
        block.data = &p.at(p.u, 1, 1, 1);
        renderer.clear_blocks();
        renderer.add_block(block);
        renderer.set_time_step(s, s * 0.1);
        movie.add_frame();
        if (!o.dump.empty()) {
          char name[32];
          std::snprintf(name, sizeof name, "/heat_%06d.raw", s);
          dump(p, cart, o.dump + name);
        }
        if (rank == 0) std::printf("step %d: frame %d\n", s, movie.frames());
      }
      if (s == o.steps) break;
      exchange_ghosts(p, cart);
      step(p, 0.1);
    }
    const std::string written = movie.close();
    if (rank == 0) std::printf("heat_diffusion: wrote %s\n", written.c_str());
    MPI_Comm_free(&cart);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "heat_diffusion: error: %s\n", e.what());
    status = 1;
  }
  MPI_Finalize();
  return status;
}
