// FrameExchange: where `scrim serve`'s HTTP workers and its render loop meet, on rank 0. Clients
// submit view requests; the loop takes only the newest (older ones not yet taken are dropped:
// the newest input wins) and publishes each frame, replacing the one before (a frame no client
// took is dropped). Clients wait, for a bounded time, for a frame newer than the one they have.
// A client that keeps several views in flight numbers them (its id and a sequence number): one
// that arrives after a later one of the same client is superseded, so the newest input still
// wins when requests overtake each other on their way in.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>

namespace scrim::app {

struct ServedFrame {
  uint64_t id = 0;        // 1, 2, ... in the order rendered
  uint64_t request = 0;   // the request it answers
  std::string image;      // PNG or JPEG; empty when the request failed
  std::string type;       // its Content-Type
  std::string meta_json;  // times, compositor, size, the equivalent `scrim render` options, or the error
};

struct Submitted {
  uint64_t request = 0;     // its number (0 when refused)
  bool refused = false;     // requests came faster than max_per_second
  bool superseded = false;  // its client already submitted a later one: dropped
};

class FrameExchange {
 public:
  static constexpr std::size_t kMaxClients = 64;  // numbered clients remembered (the least recent forgotten)
  // `client` (empty: unnumbered) and `seq`: the client's id and the view's number.
  Submitted submit(std::string request_json, const std::string& client = {}, uint64_t seq = 0,
                   int max_per_second = 500);
  // The render loop: the newest request after `seen`, waiting up to `timeout`.
  std::optional<std::pair<uint64_t, std::string>> newest_after(uint64_t seen, std::chrono::milliseconds timeout);
  void publish(ServedFrame frame);
  // A client: the newest frame after `after`, waiting up to `timeout`.
  std::optional<ServedFrame> frame_after(uint64_t after, std::chrono::milliseconds timeout);
  // Wakes every waiter for good (the server is stopping).
  void close();

 private:
  std::mutex mutex_;
  std::condition_variable request_ready_, frame_ready_;
  uint64_t requests_ = 0;
  std::string newest_;
  ServedFrame frame_;
  bool closed_ = false;
  std::chrono::steady_clock::time_point window_start_{};
  int window_count_ = 0;
  std::map<std::string, std::pair<uint64_t, uint64_t>> clients_;  // id → (newest seq, when: requests_)
};

}  // namespace scrim::app
