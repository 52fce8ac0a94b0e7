// RenderSession's outputs: the image written uncommitted on the display rank, --trace and
// --timings (every rank's record, on the display rank's clock), all renamed into place together
// once every one is written, and then the summary line.
#include <algorithm>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "clock_offset.hpp"
#include "render_session.hpp"
#ifdef SCRIM_HAVE_GL
#include "gl_pass.hpp"
#endif
#include "scrim/base/files.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/comm/collective_error.hpp"
#include "scrim/image/image_io.hpp"

namespace scrim::app {

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : (v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]));
}

nlohmann::json timings_json(const std::vector<RankRecord>& ranks) {
  nlohmann::json per_rank = nlohmann::json::array(), max, med;
  for (std::size_t r = 0; r < ranks.size(); ++r) {
    const RankRecord& t = ranks[r];
    per_rank.push_back({{"rank", r},
                        {"load_s", t.load_s},
                        {"render_s", t.render_s},
                        {"composite_s", t.composite_s},
                        {"render_end_s", t.render_end_s},
                        {"composite_end_s", t.composite_end_s},
                        {"clock_uncertainty_s", t.clock_uncertainty_s},
                        {"write_s", t.write_s},
                        {"bytes_sent", t.bytes_sent},
                        {"bytes_received", t.bytes_received},
                        {"messages_sent", t.messages_sent},
                        {"voxels_loaded", t.voxels},
                        {"rays", t.rays},
                        {"samples", t.samples},
                        {"samples_skipped", t.skipped}});
  }
  for (const char* key : {"load_s", "render_s", "composite_s", "write_s"}) {
    std::vector<double> v;
    for (const auto& r : per_rank) v.push_back(r[key].get<double>());
    max[key] = *std::max_element(v.begin(), v.end());
    med[key] = median(v);
  }
  for (const char* key : {"bytes_sent", "bytes_received"}) {
    std::vector<double> v;
    for (const auto& r : per_rank) v.push_back(static_cast<double>(r[key].get<int64_t>()));
    max[key] = *std::max_element(v.begin(), v.end());
    med[key] = median(v);
  }
  return {{"per_rank", per_rank}, {"max", max}, {"median", med}};
}

}  // namespace

void RenderSession::write(const std::filesystem::path& path, const image::Image& image) {
  // Every rank must have come through compositing: a rank that failed after the display rank
  // had its image (a non-participant in the final gather) aborts the job while the display rank
  // waits here, so that a failed job never leaves an image behind.
  comm::agree(world_, "");
  comm::collectively(world_, [&] {
    if (!display()) return;
    TraceScope scope(tracing_, "write image", "render");
    Stopwatch clock;
    image::PngOptions png{{static_cast<float>(scene_.background.r), static_cast<float>(scene_.background.g),
                           static_cast<float>(scene_.background.b), 1.0f},
                          scene_.transparent};
    auto file = std::make_unique<AtomicFile>(path);
    image::write_image(*file, image, png);
    file->close();
    pending_.push_back(std::move(file));
    record_.write_s += clock.seconds();
  });
}

void RenderSession::commit() {
  comm::collectively(world_, [&] {
    for (std::unique_ptr<AtomicFile>& file : pending_) file->commit();
    pending_.clear();
  });
}

void RenderSession::report(const RenderFlags& f, const std::string& wrote, double total_s) {
  const int P = world_.size();
  // The ranks' timestamps on the display rank's clock, from its start.
  const ClockOffset clock = clock_offset(world_, kDisplayRank);
  const double shift = t0_ + clock.offset - world_.broadcast(t0_, kDisplayRank);
  RankRecord mine = record_;
  mine.render_end_s += shift;
  mine.composite_end_s += shift;
  mine.clock_uncertainty_s = clock.uncertainty;
  std::vector<RankRecord> all = world_.allgather(mine);
  double render_max = 0, composite_max = 0, slowest_render_end = 0;
  int64_t rays = 0, samples = 0, skipped = 0, terminated = 0;
  for (const RankRecord& r : all) {
    render_max = std::max(render_max, r.render_s);
    slowest_render_end = std::max(slowest_render_end, r.render_end_s);
    composite_max = std::max(composite_max, r.composite_s);
    rays += r.rays;
    samples += r.samples;
    skipped += r.skipped;
    terminated += r.terminated;
  }
  // Ch. 6's compositing time: from the moment the slowest rank finished rendering to the final
  // image being complete on the display rank (what overlapping with rendering shortens). For a
  // frame of several composites, that of the last one.
  const double after_slowest = all[kDisplayRank].composite_end_s - slowest_render_end;
  const std::vector<std::string> traces = tracing_ ? world_.gather(trace_.to_json(world_.rank()), 0) : std::vector<std::string>{};
  comm::collectively(world_, [&] {
    if (!display() || !tracing_) return;
    auto file = std::make_unique<AtomicFile>(f.trace);
    const std::string text = trace_file(traces);
    file->write(text.data(), text.size());
    file->close();
    pending_.push_back(std::move(file));
  });
  std::string gl_device, gl_handover;  // --renderer gl: its device, and how its image reached the compositor
#ifdef SCRIM_HAVE_GL
  if (gl_) gl_device = gl_->device(), gl_handover = gl_->handover();
#endif
  comm::collectively(world_, [&] {
    if (!display() || f.timings.empty()) return;
    nlohmann::json j = {{"volume", source_->info().name},
                        {"width", scene_.width},
                        {"height", scene_.height},
                        {"ranks", P},
                        {"compositor", compositor_->name()},
                        {"renderer", scene_.depth_of_field.thin_lens() ? "thin-lens"
                                     : scene_.depth_of_field.slices  ? "slice+dof"
                                     : scene_.renderer.empty()       ? "ray"
                                                                     : scene_.renderer},
                        {"gl_device", gl_device},
                        {"gl_handover", gl_handover},
                        {"device", device_name_},
                        {"transport", compositor_transport(*compositor_)},
                        {"composites", record_.composites},
                        {"threads", scene_.render.threads},
                        {"load_s", record_.load_s},
                        {"render_s", record_.render_s},
                        {"composite_s", record_.composite_s},
                        {"composite_after_slowest_render_s", after_slowest},
                        {"frame_s", record_.frame_s},
                        {"write_s", record_.write_s},
                        {"total_s", total_s},
                        {"rays", rays},
                        {"samples", samples},
                        {"samples_skipped", skipped},
                        {"rays_terminated", terminated},
                        {"non_finite_voxels", non_finite_}};
    if (!decisions_.empty()) j["compositor_decisions"] = decisions_;  // auto: the same on every rank
    if (!frame_timings_.empty()) {  // a movie: each frame, the slowest rank's times
      nlohmann::json frames = nlohmann::json::array();
      for (const FrameTiming& t : frame_timings_)
        frames.push_back({{"frame_s", t.frame_s}, {"render_s", t.render_s}, {"composite_s", t.composite_s}});
      j["frames"] = frames;
    }
    j.update(timings_json(all));
    auto file = std::make_unique<AtomicFile>(f.timings);
    std::string text = j.dump(2) + "\n";
    file->write(text.data(), text.size());
    file->close();
    pending_.push_back(std::move(file));
  });
  // All outputs are written: now they take their names, and only then is "wrote" true.
  commit();
  if (display() && !quiet_) {
    if (P == 1)
      std::printf("scrim: wrote %s (%dx%d) — rendered in %.3f s (load %.3f s, write %.3f s)\n", wrote.c_str(),
                  scene_.width, scene_.height, record_.render_s, record_.load_s, record_.write_s);
    else if (record_.composites > 1)  // one composite per slab or lens sample
      std::printf("scrim: wrote %s (%dx%d) — %d ranks: rendered in %.3f s, composited (%s, %lld composites) in %.3f s "
                  "(the slowest rank's compositing calls)\n",
                  wrote.c_str(), scene_.width, scene_.height, P, render_max, compositor_->name().c_str(),
                  static_cast<long long>(record_.composites), composite_max);
    else
      std::printf("scrim: wrote %s (%dx%d) — %d ranks: rendered in %.3f s, composited (%s) in %.3f s after the slowest "
                  "render (%.3f s the slowest rank's compositing call)\n",
                  wrote.c_str(), scene_.width, scene_.height, P, render_max, compositor_->name().c_str(), after_slowest,
                  composite_max);
  }
}

}  // namespace scrim::app
