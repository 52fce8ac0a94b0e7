#include "composite_bench.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <thread>
#include <utility>

#include <nlohmann/json.hpp>

#include "bench_inputs.hpp"
#include "cli_values.hpp"
#include "render_delay.hpp"
#include "thread_limit.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/files.hpp"
#include "scrim/base/simulation.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/base/trace.hpp"
#include "scrim/comm/collective_error.hpp"
#include "scrim/composite/compositor.hpp"
#include "scrim/gpu/device.hpp"
#include "scrim/image/image_io.hpp"

namespace scrim::app {

namespace fs = std::filesystem;

namespace {

constexpr int kDisplayRank = 0;
// The first frames a user waits for, reported apart from the rest (auto explores in them).
constexpr std::size_t kFirstFrames = 5;

std::vector<std::string> chosen(const std::string& list) {
  std::vector<std::string> names;
  if (list == "all") {
    for (const composite::CompositorInfo& c : composite::registry())
      if (c.ordered) names.push_back(c.name);
    return names;
  }
  for (const std::string& n : split(list, ", ")) {
    composite::make_compositor(n);  // throws for unknown names
    names.push_back(n);
  }
  return names;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

void write_text(const fs::path& path, const std::string& text) {
  AtomicFile file(path);
  file.write(text.data(), text.size());
  file.commit();
}

// --json and --trace against each other and against every file the run reads (--params, a
// file: render delay, a render: volume, a dump: directory's files); --dump must not be the
// dump: source it reads.
void check_bench_outputs(const BenchFlags& f) {
  std::vector<fs::path> inputs{f.compositing.params};
  if (f.render_delay.rfind("file:", 0) == 0) inputs.emplace_back(f.render_delay.substr(5));
  if (f.source.rfind("render:", 0) == 0) inputs.emplace_back(f.source.substr(7));
  if (f.source.rfind("dump:", 0) == 0) {
    const fs::path dir = f.source.substr(5);
    std::error_code ec;
    if (!f.dump.empty() && fs::exists(dir, ec) && fs::equivalent(dir, f.dump, ec))
      throw Error(cat("--dump '", f.dump, "' is the --source dump:", dir.string(), " directory that this run reads; "
                      "choose another directory"));
    for (const auto& e : fs::directory_iterator(dir, ec)) inputs.push_back(e.path());
  }
  check_outputs({{"--json", f.json}, {"--trace", f.trace}}, inputs);
}

// What one (compositor, encoding) pair measured over its frames.
struct Run {
  std::string name, label;
  composite::Encoding encoding;
  std::unique_ptr<gpu::Device> device;  // --device: TOD-Tree on device buffers
  std::unique_ptr<composite::Compositor> c;
  std::vector<double> times, frames, encodes, blends;
  std::vector<double> every_time;  // times' figure of every frame, the warm-up's included: a user's first frames
  std::vector<double> starts;  // of the timed frames, from the first pair's first frame
  composite::Stats last;
  image::Image out;
};

class CompositeBench {
 public:
  explicit CompositeBench(const BenchFlags& f)
      : f_(f), world_(comm::Communicator::world()), me_(world_.rank()), P_(world_.size()), display_(me_ == kDisplayRank) {
    set_up();
    make_runs();
  }

  // Sequential: each pair's frames in a row, reported as it ends. Interleaved: frame by frame
  // through the pairs, so that what the shared machine does meanwhile falls on all of them alike.
  void run() {
    print_header();
    if (!f_.trace.empty()) {
      world_.barrier();
      trace_.restart();
    }
    const int frames = f_.warmup + f_.frames;
    if (f_.interleave) {
      for (int frame = 0; frame < frames; ++frame)
        for (Run& run : runs_) time_frame(run, frame);
      for (Run& run : runs_) report(run);
    } else {
      for (Run& run : runs_) {
        for (int frame = 0; frame < frames; ++frame) time_frame(run, frame);
        report(run);
      }
    }
    write_outputs();
  }

 private:
  // The options, the inputs, the context and the serial reference; --dump. Collective.
  void set_up() {
    // Every rank runs the same frames of the same compositors (a rank given other --frames would
    // wait for ever in a frame the others never start).
    const std::string loops = cat(f_.size, "|", f_.compositors, "|", f_.encodings, "|", f_.frames, "|", f_.warmup, "|",
                                  f_.interleave, "|", f_.json.empty(), f_.trace.empty(), f_.dump.empty(), f_.timing_only);
    comm::agree(world_, world_.broadcast(loops, kDisplayRank) == loops
                            ? std::string()
                            : "this rank was given other parameters than rank 0 (size, compositors, frames or outputs "
                              "differ); every rank must run the same command line");
    comm::collectively(world_, [&] {  // every check on every rank, before the inputs' collectives
      const bool dumped = f_.source.rfind("dump:", 0) == 0;
      if (!f_.size.empty()) std::tie(w_, h_) = parse_size(f_.size, "--size");
      else if (dumped) std::tie(w_, h_) = dumped_size(f_.source);
      else std::tie(w_, h_) = std::pair{1024, 1024};
      const std::vector<double> bg = parse_doubles(f_.background, 4, "--background");
      if (!std::all_of(bg.begin(), bg.end(), [](double v) { return v >= 0 && v <= 1; }) || bg[0] > bg[3] ||
          bg[1] > bg[3] || bg[2] > bg[3])
        throw Error(cat("--background ", f_.background, " must be premultiplied r,g,b,a in [0, 1] with r, g, b ≤ a"));
      if (f_.frames < 1) throw Error("--frames must be at least 1");
      if (f_.warmup < 0) throw Error("--warmup must be 0 or more");
      if (f_.start != "synchronous" && f_.start != "asynchronous")
        throw Error(cat("--start '", f_.start, "' must be synchronous (after every rank rendered) or asynchronous"));
      options_ = f_.compositing.options();
      for (const std::string& e : split(f_.encodings, ",")) {  // each --encodings value, before anything runs
        CompositeFlags one = f_.compositing;
        one.encoding = e;
        (void)one.options();
      }
      names_ = chosen(f_.compositors);
      if (names_.empty()) throw Error(cat("--compositors '", f_.compositors, "' names no compositor; give names or all"));
      for (const std::string& n : names_)
        reserved_ = std::max(reserved_, composite::make_compositor(n)->reserved_rank(P_, options_));
      check_threads(f_.threads, "--threads");
      // Every rank writes its partial image there: every rank checks.
      if (!f_.dump.empty() && !fs::is_directory(f_.dump))
        throw Error(cat("--dump '", f_.dump, "' is not a directory; create it first"));
      check_bench_outputs(f_);
      if (f_.timing_only) sim::enable_timing_only(f_.gamma >= 0 ? f_.gamma : options_.machine.gamma);
      if (f_.sim_active != 1) {
        if (!f_.timing_only) throw Error("--sim-active-fraction models pieces without pixels: it needs --timing-only");
        sim::set_active_fraction(f_.sim_active);
      }
    });
    in_ = make_inputs(f_.source, f_.seed, w_, h_, world_, reserved_);  // each rank's reads in collectives of their own
    comm::collectively(world_, [&] { delay_.emplace(f_.render_delay, f_.delay_seed, in_.render_s, in_.work); });
    comm::collectively(world_, [&] {
      std::vector<double> bg = parse_doubles(f_.background, 4, "--background");
      ctx_ = composite::make_context(world_, in_.order, in_.mine.rect(), w_, h_,
                                     image::Rgba{static_cast<float>(bg[0]), static_cast<float>(bg[1]),
                                                 static_cast<float>(bg[2]), static_cast<float>(bg[3])},
                                     kDisplayRank, options_, f_.threads, in_.row_active);
    });
    // The serial reference, for the error column (not in timing-only simulation: its pixels are
    // garbage, and P full images on one rank would not fit).
    const std::vector<image::Image> inputs = f_.timing_only ? std::vector<image::Image>{} : gather_inputs(ctx_, in_.mine);
    if (display_ && !f_.timing_only) reference_ = composite::serial_reference(inputs, ctx_.background, f_.threads);
    if (!f_.dump.empty()) comm::collectively(world_, [&] { dump_inputs(f_.dump, ctx_, in_.mine); });
    encode_inputs();
    slowest_encode_ = world_.max(encode_seconds_);
  }

  // Under a sparse or automatic encoding, the inputs' runs, made as the renderer makes them (on
  // its threads, after its last tile; scrim render pays it in its render time), outside the
  // timed frames; how long it took is reported. --encode-in-frame: none.
  void encode_inputs() {
    bool wanted = options_.wire.encoding != composite::Encoding::dense;
    for (const std::string& e : split(f_.encodings, ",")) wanted |= e != "dense";
    if (!wanted || f_.encode_in_frame || f_.timing_only || in_.mine.rect().empty() ||
        options_.wire.pixels != image::PixelFormat::f32 || options_.wire.compression != composite::Compression::none)
      return;
    Stopwatch clock;
    runs_of_inputs_ = image::SparseImage::encode(in_.mine, in_.mine.rect(), image::PixelFormat::f32, SIZE_MAX, f_.threads);
    encode_seconds_ = clock.seconds();
    ctx_.encoded = {&in_.mine, &*runs_of_inputs_};
  }

  // Each compositor with each encoding of --encodings (or just --encoding).
  void make_runs() {
    std::vector<std::pair<std::string, composite::Encoding>> pairs;
    for (const std::string& name : names_) {
      if (f_.encodings.empty() || !composite::compositor_info(name).uses_wire) {  // IceT sends its own run-length images
        pairs.emplace_back(name, options_.wire.encoding);
        continue;
      }
      for (const std::string& e : split(f_.encodings, ",")) {
        CompositeFlags one = f_.compositing;
        one.encoding = e;
        pairs.emplace_back(name, one.options().wire.encoding);
      }
    }
    for (const auto& [name, encoding] : pairs) {
      Run& run = runs_.emplace_back();
      run.name = name;
      run.encoding = encoding;
      const composite::CompositorInfo& info = composite::compositor_info(name);
      run.label = (encoding == composite::Encoding::dense && f_.encodings.empty()) || !info.uses_wire
                      ? name
                      : cat(name, " [", composite::name_of(encoding), "]");
      ctx_.options.wire.encoding = encoding;
      comm::collectively(world_, [&] {
        run.c = info.on_device ? make_compositor_on_device(name, f_.compositing, run.device) : info.make();
      });
      comm::collectively(world_, [&] { run.c->validate(ctx_); });
    }
  }

  void print_header() {
    if (!display_) return;
    std::printf("%d ranks, %dx%d, source %s, %d frames (+%d warm-up)", P_, w_, h_, f_.source.c_str(), f_.frames, f_.warmup);
    if (reserved_ >= 0) std::printf("; rank %d holds no image (DSRB's scheduler)", reserved_);
    if (!delay_->none())
      std::printf("\nrender delay %s (seed %u), others start %s; times run from the slowest render's end to the final image",
                  f_.render_delay.c_str(), f_.delay_seed, f_.start.c_str());
    else
      std::printf("; times are the slowest rank's");
    if (slowest_encode_ >= 0)
      std::printf("\ninputs encoded as runs beforehand, as the renderer does (slowest rank %.3f ms; --encode-in-frame: not)",
                  1e3 * slowest_encode_);
    std::printf("\n%-30s %10s %10s %10s %10s %12s %12s %10s %9s %9s %9s %10s %9s %9s  %s\n", "compositor", "median ms",
                "min ms", "max ms", "frame ms", "sent max MB", "sent all MB", "wire/dense", "encode ms", "blend ms",
                "comm ms", "max error", "1-5 ms", "6+ ms", "parameters");
  }

  // One frame: barrier, "render" (this rank's delay), composite; what it took.
  void time_frame(Run& run, int frame) {
    composite::Compositor* c = run.c.get();
    ctx_.options.wire.encoding = run.encoding;
    composite::Stats stats;
    const bool traced = !f_.trace.empty() && frame == f_.warmup + f_.frames - 1;
    if (traced) {
      trace_.set_category(run.name);
      stats.trace = &trace_;
    }
    const bool overlaps = c->overlaps_rendering();  // auto may change its mind between frames
    c->prepare(in_.mine, ctx_);
    const double wait = me_ == reserved_ ? 0.0 : delay_->seconds(frame, me_, P_);  // the reserved rank renders nothing
    world_.barrier();
    const double t0 = world_.wtime();
    if (bench_t0_ < 0) bench_t0_ = t0;
    std::optional<TraceScope> whole;
    if (traced) whole.emplace(&trace_, run.name.c_str());
    if (overlaps) c->start(ctx_, stats);
    // The render is timed from start()'s return: what start() costs is the compositor's, in the
    // frame (from t0) and not in the render time that auto reads as imbalance.
    const double render_t0 = world_.wtime();
    if (wait > 0) {
      TraceScope rendering(traced ? &trace_ : nullptr, "render (simulated)", "render");
      render(*c, wait, overlaps, render_t0);
    }
    const double rendered = world_.wtime() - render_t0;
    ctx_.render_seconds = rendered;
    ctx_.render_end = seconds_now();
    if (!overlaps && f_.start == "synchronous") world_.barrier();
    try {
      run.out = c->compose(in_.mine, ctx_, stats);
    } catch (const std::exception& e) {  // mid-communication: the other ranks may wait for this one
      comm::abort_job(world_, cat("compositing with ", run.label, " failed: ", e.what()));
    }
    whole.reset();
    // The final image is complete when the compositor says (IceT: when icetCompositeImage returns,
    // before the adapter copies it out of IceT's buffer), else when compose() returns.
    const double done = (stats.complete_wtime >= 0 ? stats.complete_wtime : world_.wtime()) - t0;
    // Ch. 6's compositing time: the final image on the display, less the slowest render.
    const double slowest_render = world_.max(rendered);
    const double final_image = world_.broadcast(done, ctx_.display_rank);
    const double frame_time = world_.max(done);
    run.every_time.push_back(delay_->none() ? frame_time : final_image - slowest_render);
    if (frame >= f_.warmup) {  // the first frames warm up
      run.times.push_back(delay_->none() ? frame_time : final_image - slowest_render);
      run.frames.push_back(frame_time);
      run.encodes.push_back(world_.max(stats.encode_seconds));
      run.blends.push_back(world_.max(stats.blend_seconds));
      run.starts.push_back(t0 - bench_t0_);
    }
    run.last = stats;
  }

  // "Rendering": this rank waits its delay; an overlapping compositor is served meanwhile.
  void render(composite::Compositor& c, double wait, bool overlaps, double render_t0) {
    if (sim::available()) {  // simulated time: busy in slices of 50 µs, serving an overlapping compositor between
      for (double left = wait; left > 0;) {
        const double d = overlaps ? std::min(left, 50e-6) : left;
        sim::compute(d);
        left -= d;
        if (overlaps) c.progress();
      }
      return;
    }
    while (world_.wtime() - render_t0 < wait) {
      if (overlaps) c.progress();
      std::this_thread::sleep_for(std::chrono::microseconds(overlaps ? 20 : 200));
    }
  }

  // The table row and the JSON record of one pair.
  void report(Run& run) {
    const composite::Compositor& c = *run.c;
    const composite::Stats& last = run.last;
    const double sent_max = world_.max(static_cast<double>(last.bytes_sent));
    const double sent_all = static_cast<double>(world_.sum(last.bytes_sent));
    const double dense_all = static_cast<double>(world_.sum(last.dense_bytes_sent));
    const double in_place_all = static_cast<double>(world_.sum(last.bytes_read_in_place));
    const double messages_max = world_.max(static_cast<double>(last.messages_sent));
    const double messages_all = static_cast<double>(world_.sum(last.messages_sent));
    const double error = display_ && !f_.timing_only ? image::max_abs_difference(run.out, reference_) : 0.0;
    const nlohmann::json figures = gathered_figures(last);
    if (!f_.dump.empty() && display_) image::write_npy(fs::path(f_.dump) / cat("final_", run.name, ".npy"), run.out);
    if (!display_) return;
    const std::vector<double>& times = run.times;
    const double med = median(times), frame_med = median(run.frames);
    const double lo = *std::min_element(times.begin(), times.end()), hi = *std::max_element(times.begin(), times.end());
    char error_cell[32] = "n/a";  // timing-only simulation: the pixels are garbage
    if (!f_.timing_only) std::snprintf(error_cell, sizeof error_cell, "%.2g", error);
    const double encode_med = median(run.encodes), blend_med = median(run.blends);
    const double ratio = dense_all > 0 ? sent_all / dense_all : 1.0;
    // Frames 1–5 and 6+ of the whole run, its warm-up included (frame 1 is the first one a user waits for).
    const auto split_at = run.every_time.begin() + static_cast<std::ptrdiff_t>(std::min(kFirstFrames, run.every_time.size()));
    const double first_med = median({run.every_time.begin(), split_at});
    const std::vector<double> steady(split_at, run.every_time.end());
    char steady_cell[32] = "n/a";
    if (!steady.empty()) std::snprintf(steady_cell, sizeof steady_cell, "%.3f", 1e3 * median(steady));
    std::printf("%-30s %10.3f %10.3f %10.3f %10.3f %12.2f %12.2f %10.3f %9.3f %9.3f %9.3f %10s %9.3f %9s  %s\n",
                run.label.c_str(), 1e3 * med, 1e3 * lo, 1e3 * hi, 1e3 * frame_med, sent_max / 1e6, sent_all / 1e6, ratio,
                1e3 * encode_med, 1e3 * blend_med, 1e3 * std::max(0.0, med - encode_med - blend_med), error_cell,
                1e3 * first_med, steady_cell,
                (c.parameters(ctx_) + (in_place_all > 0 ? cat("; ", in_place_all / 1e6, " MB read in place") : "")).c_str());
    std::fflush(stdout);
    results_.push_back({{"compositor", c.name()},
                        {"label", run.label},
                        {"encoding", composite::compositor_info(run.name).uses_wire ? composite::name_of(run.encoding) : "icet"},
                        {"pixel_format", f_.compositing.pixel_format},
                        {"compression", f_.compositing.compress},
                        {"wire_over_dense", ratio},
                        {"dense_bytes_total", dense_all},
                        {"encode_median_s", encode_med},
                        {"inputs_encode_s", slowest_encode_ >= 0 ? nlohmann::json(slowest_encode_) : nlohmann::json(nullptr)},
                        {"blend_median_s", blend_med},
                        {"transport", compositor_transport(c)},
                        {"parameters", c.parameters(ctx_)},
                        {"ranks", P_},
                        {"width", w_},
                        {"height", h_},
                        {"source", f_.source},
                        {"render_delay", f_.render_delay},
                        {"delay_seed", f_.delay_seed},
                        {"start", c.overlaps_rendering() ? "overlapped" : f_.start},
                        {"decision", last.decision},
                        {"frames", f_.frames},
                        {"median_s", med},
                        {"min_s", lo},
                        {"max_s", hi},
                        {"times_s", times},
                        {"frame_median_s", frame_med},
                        {"frame_times_s", run.frames},
                        {"frame_starts_s", run.starts},
                        {"first_frames_median_s", first_med},
                        {"steady_median_s", steady.empty() ? nlohmann::json(nullptr) : nlohmann::json(median(steady))},
                        {"every_frame_times_s", run.every_time},
                        {"max_abs_error", f_.timing_only ? nlohmann::json(nullptr) : nlohmann::json(error)},
                        {"timing_only", f_.timing_only},
                        {"bytes_sent_max", sent_max},
                        {"bytes_sent_total", sent_all},
                        {"bytes_read_in_place_total", in_place_all},
                        {"messages_sent_max", messages_max},
                        {"messages_sent_total", messages_all},
                        {"figures", figures}});
  }

  // Figures particular to the compositor (DSRB's scheduler), from whichever rank has them. (A
  // rank without any sends an empty text.)
  nlohmann::json gathered_figures(const composite::Stats& last) {
    nlohmann::json figures = nlohmann::json::object();
    for (const std::string& text :
         world_.gather(last.figures.empty() ? std::string() : nlohmann::json(last.figures).dump(), ctx_.display_rank)) {
      if (text.empty()) continue;
      const nlohmann::json one = nlohmann::json::parse(text);  // items() refers into it
      for (const auto& [key, value] : one.items()) figures[key] = value;
    }
    return figures;
  }

  void write_outputs() {
    comm::collectively(world_, [&] {
      if (display_ && !f_.json.empty()) write_text(f_.json, results_.dump(2) + "\n");
    });
    if (f_.trace.empty()) return;
    const std::vector<std::string> traces = world_.gather(trace_.to_json(me_), 0);
    comm::collectively(world_, [&] {
      if (display_) write_text(f_.trace, trace_file(traces));
    });
  }

  const BenchFlags& f_;
  const comm::Communicator world_;
  const int me_, P_;
  const bool display_;
  int w_ = 0, h_ = 0;
  BenchInputs in_;
  std::vector<std::string> names_;
  composite::Options options_;
  int reserved_ = -1;
  std::optional<RenderDelay> delay_;
  composite::Context ctx_;
  image::Image reference_;
  std::optional<image::SparseImage> runs_of_inputs_;  // ctx_.encoded's
  double encode_seconds_ = -1, slowest_encode_ = -1;
  Trace trace_;  // the last timed frame of every compositor, on one timeline
  std::vector<Run> runs_;
  nlohmann::json results_ = nlohmann::json::array();
  double bench_t0_ = -1;
};

}  // namespace

void run_bench(const BenchFlags& f) { CompositeBench(f).run(); }

}  // namespace scrim::app
