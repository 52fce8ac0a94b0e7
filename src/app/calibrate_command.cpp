// scrim calibrate (under mpirun, at least 2 ranks): measures the cost model's α, β and γ on this
// machine and MPI, and writes them as JSON for `scrim model --params` and TOD-Tree's automatic
// parameters.
//   α  half the round-trip time of a one-float message between ranks 0 and 1 (median of many)
//   β  the one-way time of a 1 Mi-pixel (16 MiB) message, less α, per 16-byte pixel
//   γ  the time per pixel of the over kernel on a 2048² image, on every thread of rank 0
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <ctime>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "thread_limit.hpp"
#include "scrim/base/aligned_buffer.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/files.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/comm/collective_error.hpp"
#include "scrim/comm/request.hpp"
#include "scrim/image/blend.hpp"

namespace scrim::app {

namespace {

struct CalibrateFlags {
  std::string output = "calibration.json";
  int repeats = 200, threads = 0;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Fastest round trip of `floats` floats between ranks 0 and 1. The fastest, not the median:
// interference from other jobs (or oversubscribed ranks) only ever adds time, and α and β of
// the model are the uncontended costs; with the median a noisy node can make β come out ≤ 0.
double round_trip(const comm::Communicator& c, std::size_t floats, int repeats) {
  AlignedBuffer<float> buffer(std::max<std::size_t>(floats, 1));
  buffer.fill(0.5f);
  std::vector<double> times;
  for (int i = 0; i < repeats + 2; ++i) {
    c.barrier();
    const double t0 = c.wtime();
    if (c.rank() == 0) {
      comm::Request::send(c, buffer.span().first(floats), 1, 7).wait();
      comm::Request::receive(c, buffer.span().first(floats), 1, 7).wait();
    } else if (c.rank() == 1) {
      comm::Request::receive(c, buffer.span().first(floats), 0, 7).wait();
      comm::Request::send(c, buffer.span().first(floats), 0, 7).wait();
    }
    if (i >= 2) times.push_back(c.wtime() - t0);
  }
  return c.broadcast(*std::min_element(times.begin(), times.end()), 0);
}

void run_calibrate(const CalibrateFlags& f) {
  const comm::Communicator world = comm::Communicator::world();
  // Both ranks send the same messages as many times: other --repeats would pair a 4-byte receive
  // with a 16 MiB send.
  const std::string mine = cat(f.repeats, "|", f.threads, "|", f.output);
  comm::agree(world, world.broadcast(mine, 0) == mine
                         ? std::string()
                         : "this rank was given other parameters than rank 0 (--repeats, --threads or -o differ); every "
                           "rank must run the same command line");
  comm::collectively(world, [&] {
    if (world.size() < 2)
      throw Error("scrim calibrate measures messages between ranks: run it under mpirun with at least 2 ranks "
                  "(one per node, on the nodes you will render on)");
    if (f.repeats < 3 || f.repeats > 100000)
      throw Error(cat("--repeats ", f.repeats, " must be between 3 and 100000 (round trips per measurement)"));
    check_threads(f.threads, "--threads");
    if (world.rank() == 0) AtomicFile probe(f.output);  // fail now, not after measuring, if unwritable
  });
  const double alpha = round_trip(world, 1, f.repeats) / 2;
  const std::size_t pixels = std::size_t{1} << 20;
  const double big = round_trip(world, 4 * pixels, std::max(5, f.repeats / 20)) / 2;
  if (big <= alpha)
    throw Error("scrim calibrate: a 16 MiB message was no slower than a 4-byte one, so β cannot be measured; "
                "the ranks are probably contending for cores: rerun on idle nodes or with more --repeats");
  const double beta = (big - alpha) / static_cast<double>(pixels);
  // γ: the over kernel of the compositors, as they run it (all threads of the rank).
  double gamma = 0;
  if (world.rank() == 0) {
    const int64_t n = 2048 * 2048;
    AlignedBuffer<float> a(static_cast<std::size_t>(4 * n)), b(a.size()), out(a.size());
    a.fill(0.25f);
    b.fill(0.5f);
    out.fill(0.0f);
    std::vector<double> times;
    for (int i = 0; i < 12; ++i) {
      Stopwatch clock;
      image::blend_over(a.data(), b.data(), out.data(), n, f.threads);
      if (i >= 2) times.push_back(clock.seconds());
    }
    gamma = median(times) / static_cast<double>(n);
  }
  gamma = world.broadcast(gamma, 0);
  if (world.rank() != 0) return;
  std::time_t now = std::time(nullptr);
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%d", std::gmtime(&now));
  nlohmann::json j = {{"alpha_s", alpha},
                      {"beta_s_per_pixel", beta},
                      {"gamma_s_per_pixel", gamma},
                      {"ranks", world.size()},
                      {"threads", f.threads},
                      {"date", date},
                      {"how", "alpha: half the fastest round trip of a 1-float message between ranks 0 and 1; beta: "
                              "half the fastest 16 MiB round trip less alpha, per 16-byte pixel; gamma: the median over kernel "
                              "on a 2048x2048 image, per pixel"}};
  AtomicFile file(f.output);
  std::string text = j.dump(2) + "\n";
  file.write(text.data(), text.size());
  file.commit();
  std::printf("α = %.3g s, β = %.3g s/pixel (%.2f GB/s), γ = %.3g s/pixel; wrote %s\n", alpha, beta,
              beta > 0 ? 16e-9 / beta : 0.0, gamma, f.output.c_str());
}

}  // namespace

Action add_calibrate_command(CLI::App& app) {
  auto f = std::make_shared<CalibrateFlags>();
  CLI::App* cmd = app.add_subcommand("calibrate", "Measure the cost model's alpha, beta, gamma (under mpirun, >= 2 ranks)");
  cmd->add_option("-o,--output", f->output, "JSON file to write")->capture_default_str();
  cmd->add_option("--repeats", f->repeats, "Round trips for alpha")->capture_default_str();
  cmd->add_option("--threads", f->threads, "Threads for the blend kernel (default: all)");
  return [f] { run_calibrate(*f); };
}

}  // namespace scrim::app
