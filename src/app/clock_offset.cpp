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
std::array<float, 4> bits(double first, double second) {
  std::array<float, 4> b{};
  std::memcpy(b.data(), &first, sizeof first);
  std::memcpy(b.data() + 2, &second, sizeof second);
  return b;
}
double value(const std::array<float, 4>& b, int which) {
  double v = 0;
  std::memcpy(&v, b.data() + 2 * which, sizeof v);
  return v;
}

}  // namespace

ClockOffset clock_offset(const comm::Communicator& world, int root) {
  if (world.size() == 1) return {};
  std::array<float, 4> message{};
  if (world.rank() != root) {
    for (int i = 0; i < kRoundTrips; ++i) {
      comm::Request::receive(world, std::span<float>(message), root, kTag).wait();
      message = bits(world.wtime(), 0);
      comm::Request::send(world, std::span<const float>(message), root, kTag).wait();
    }
    comm::Request::receive(world, std::span<float>(message), root, kTag).wait();
    return {value(message, 0), value(message, 1)};
  }
  for (int r = 0; r < world.size(); ++r) {
    if (r == root) continue;
    double best = std::numeric_limits<double>::infinity(), offset = 0;
    for (int i = 0; i < kRoundTrips; ++i) {
      const double sent = world.wtime();
      comm::Request::send(world, std::span<const float>(message), r, kTag).wait();
      comm::Request::receive(world, std::span<float>(message), r, kTag).wait();
      const double back = world.wtime(), theirs = value(message, 0);
      if (back - sent < best) {
        best = back - sent;
        offset = 0.5 * (sent + back) - theirs;  // root's clock minus theirs
      }
    }
    message = bits(offset, 0.5 * best);
    comm::Request::send(world, std::span<const float>(message), r, kTag).wait();
  }
  return {};
}

}  // namespace scrim::app
