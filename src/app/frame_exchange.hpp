// FrameExchange: where `scrim serve`'s HTTP workers and its render loop meet, on rank 0. Clients
// submit view requests; the loop takes only the newest (older ones not yet taken are dropped:
// the newest input wins) and publishes each frame, replacing the one before (a frame no client
// took is dropped). Clients wait, for a bounded time, for a frame newer than the one they have.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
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

class FrameExchange {
 public:
  // Returns the request's number; 0 when requests come faster than `max_per_second` (refused).
  uint64_t submit(std::string request_json, int max_per_second = 500);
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
};

}  // namespace scrim::app
