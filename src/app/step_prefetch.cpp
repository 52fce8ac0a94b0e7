#include "step_prefetch.hpp"

#include <fstream>
#include <string>

#include "scrim/base/error.hpp"
#include "scrim/base/timer.hpp"

namespace scrim::app {

StepPrefetcher::StepPrefetcher(const volume::VolumeSeries& series, std::vector<int64_t> steps, Box3i region,
                               const scene::VolumeSpec& spec, int depth)
    : series_(series), steps_(std::move(steps)), region_(region), spec_(spec), depth_(depth) {}

StepPrefetcher::~StepPrefetcher() {
  // A read still in flight (after a failure) finishes before the series it reads goes.
  for (std::future<Read>& f : in_flight_)
    if (f.valid()) f.wait();
}

namespace {

// Bytes this thread has read through read()/pread() so far (Linux's /proc/thread-self/io rchar):
// what a step's read took from its files, headers included; 0 where there is no such file.
int64_t thread_bytes_read() {
  std::ifstream io("/proc/thread-self/io");
  std::string key;
  int64_t value = 0;
  while (io >> key >> value)
    if (key == "rchar:") return value;
  return 0;
}

}  // namespace

StepPrefetcher::Read StepPrefetcher::read(int64_t step) const {
  Stopwatch clock;
  Read r;
  const int64_t before = thread_bytes_read();
  if (!region_.empty()) r.loaded = load_region(*series_.open_step(step), region_, spec_);
  r.file_bytes = thread_bytes_read() - before;
  r.seconds = clock.seconds();
  return r;
}

void StepPrefetcher::start_ahead() {
  while (next_ < steps_.size() && in_flight_.size() < static_cast<std::size_t>(depth_)) {
    const int64_t step = steps_[next_++];
    in_flight_.push_back(std::async(std::launch::async, [this, step] { return read(step); }));
  }
}

LoadedVolume StepPrefetcher::take(std::size_t index) {
  Stopwatch wait;
  Read r;
  if (!in_flight_.empty() && index == next_ - in_flight_.size()) {
    std::future<Read> f = std::move(in_flight_.front());
    in_flight_.pop_front();
    r = f.get();
  } else {
    if (index != next_ || !in_flight_.empty()) throw InternalError("StepPrefetcher::take: steps out of order");
    ++next_;
    r = read(steps_[index]);
  }
  wait_s_ += wait.seconds();
  read_s_ += r.seconds;
  bytes_ += static_cast<int64_t>(r.loaded.volume.byte_count());
  file_bytes_ += r.file_bytes;
  return std::move(r.loaded);
}

}  // namespace scrim::app
