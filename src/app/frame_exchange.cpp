#include "frame_exchange.hpp"

namespace scrim::app {

uint64_t FrameExchange::submit(std::string request_json, int max_per_second) {
  std::lock_guard lock(mutex_);
  const auto now = std::chrono::steady_clock::now();
  if (now - window_start_ >= std::chrono::seconds(1)) {
    window_start_ = now;
    window_count_ = 0;
  }
  if (++window_count_ > max_per_second) return 0;
  newest_ = std::move(request_json);
  request_ready_.notify_all();
  return ++requests_;
}

std::optional<std::pair<uint64_t, std::string>> FrameExchange::newest_after(uint64_t seen,
                                                                           std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  if (!request_ready_.wait_for(lock, timeout, [&] { return closed_ || requests_ > seen; }) || closed_)
    return std::nullopt;
  return std::make_pair(requests_, newest_);
}

void FrameExchange::publish(ServedFrame frame) {
  std::lock_guard lock(mutex_);
  frame.id = frame_.id + 1;
  frame_ = std::move(frame);
  frame_ready_.notify_all();
}

std::optional<ServedFrame> FrameExchange::frame_after(uint64_t after, std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  if (!frame_ready_.wait_for(lock, timeout, [&] { return closed_ || frame_.id > after; }) || closed_)
    return std::nullopt;
  return frame_;
}

void FrameExchange::close() {
  std::lock_guard lock(mutex_);
  closed_ = true;
  request_ready_.notify_all();
  frame_ready_.notify_all();
}

}  // namespace scrim::app
