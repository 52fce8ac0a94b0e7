#include "clock_offset.hpp"

#include <array>
#include <cstring>
#include <limits>

#include "scrim/comm/request.hpp"

namespace scrim::app {

namespace {

constexpr int kTag = 7301;
constexpr int kRoundTrips = 4;

// A double travels as the bytes of two floats (what Request sends and receives), never
// computed with, so every bit arrives.
std::array<float, 2> bits(double v) {
  std::array<float, 2> b{};
  std::memcpy(b.data(), &v, sizeof v);
  return b;
}
double value(const std::array<float, 2>& b) {
  double v = 0;
  std::memcpy(&v, b.data(), sizeof v);
  return v;
}

}  // namespace

double clock_offset(const comm::Communicator& world, int root) {
  if (world.size() == 1) return 0;
  std::array<float, 2> message{};
  if (world.rank() != root) {
    for (int i = 0; i < kRoundTrips; ++i) {
      comm::Request::receive(world, std::span<float>(message), root, kTag).wait();
      message = bits(world.wtime());
      comm::Request::send(world, std::span<const float>(message), root, kTag).wait();
    }
    comm::Request::receive(world, std::span<float>(message), root, kTag).wait();
    return value(message);
  }
  for (int r = 0; r < world.size(); ++r) {
    if (r == root) continue;
    double best = std::numeric_limits<double>::infinity(), offset = 0;
    for (int i = 0; i < kRoundTrips; ++i) {
      const double sent = world.wtime();
      comm::Request::send(world, std::span<const float>(message), r, kTag).wait();
      comm::Request::receive(world, std::span<float>(message), r, kTag).wait();
      const double back = world.wtime(), theirs = value(message);
      if (back - sent < best) {
        best = back - sent;
        offset = 0.5 * (sent + back) - theirs;  // root's clock minus theirs
      }
    }
    message = bits(offset);
    comm::Request::send(world, std::span<const float>(message), r, kTag).wait();
  }
  return 0;
}

}  // namespace scrim::app
