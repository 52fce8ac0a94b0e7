// DSRB's scheduler on its own (no MPI): the time to build the region chains (Algorithm 4) and
// the time to answer one message (Algorithm 5: take it in, decide, for the dissertation's
// "response"), for rank counts up to thousands. The partial images are the screen footprints of
// a k-d decomposition of a cube under a three-quarter view, as composite-bench --source brick.
// A frame is replayed: ranks report in a random order, and every rank that received a merge
// reports ready again after the messages already waiting.
//
//   build/bin/dsrb_scheduler_bench [--ranks 64,256,1024,2048] [--size 4096] [--regions 16]
//                                   [--group 2] [--repeats 11]
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <deque>
#include <map>
#include <random>

#include "scrim/base/strings.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/comm/dsrb_scheduler.hpp"
#include "scrim/comm/schedule.hpp"
#include "scrim/partition/kd_tree.hpp"
#include "scrim/scene/camera.hpp"

namespace {

using scrim::Rect;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("DSRB scheduler: chain construction and response time");
  std::string ranks_list = "64,256,1024,2048";
  int size = 4096, regions = 16, group = 2, repeats = 11;
  app.add_option("--ranks", ranks_list, "Rank counts")->capture_default_str();
  app.add_option("--size", size, "Image side in pixels")->capture_default_str();
  app.add_option("--regions", regions, "Regions")->capture_default_str();
  app.add_option("--group", group, "Largest merge group (2: DSRB; more: dsrb-tod)")->capture_default_str();
  app.add_option("--repeats", repeats, "Frames per rank count (medians)")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  std::printf("%8s %8s %14s %16s %16s %10s\n", "ranks", "regions", "build ms", "response us", "max response us",
              "messages");
  for (const std::string& text : scrim::split(ranks_list, ",")) {
    const int P = std::stoi(text);
    scrim::volume::Grid grid{{1025, 1025, 1025}, {1, 1, 1}, {0, 0, 0}};
    scrim::partition::KdTree tree(grid, P);
    scrim::scene::Camera camera =
        scrim::scene::Camera::orbit(grid.world_bounds(), 30, 20, 1, {0, 1, 0}, size, size, 30, false);
    const std::vector<int> order = tree.visibility_order(camera);
    std::vector<Rect> expected;
    Rect all;
    for (int r : order) {
      const scrim::Box3d& b = tree.brick(r);
      expected.push_back(camera.screen_rect({grid.world(b.lo), grid.world(b.hi)}));
      all = scrim::bounding(all, expected.back());
    }
    const std::vector<Rect> strips = scrim::comm::split_rows(all, regions);
    std::vector<double> build, response_mean, response_max;
    int messages = 0;
    for (int rep = 0; rep < repeats; ++rep) {
      scrim::Stopwatch clock;
      scrim::comm::DsrbScheduler s(order, expected, strips, {.group = group});
      build.push_back(clock.seconds());
      std::mt19937 rng(static_cast<unsigned>(rep + 1));
      std::vector<int> arrival = order;
      std::shuffle(arrival.begin(), arrival.end(), rng);
      std::deque<std::pair<int, std::vector<int>>> queue;
      for (int r : arrival) queue.push_back({r, {}});
      std::vector<double> times;
      while (!queue.empty()) {
        auto [rank, done] = queue.front();
        queue.pop_front();
        scrim::Stopwatch answer;
        if (done.empty())
          s.first_contact(rank, expected[static_cast<std::size_t>(std::find(order.begin(), order.end(), rank) - order.begin())]);
        else
          s.ready(rank, done);
        scrim::comm::DsrbDecision d = s.decide();
        times.push_back(answer.seconds());
        // Receivers of non-final merges report ready after what is already waiting.
        std::map<int, std::vector<int>> again;
        for (const auto& [r, merges] : d.merges)
          for (const scrim::comm::DsrbMerge& m : merges)
            if (m.members[static_cast<std::size_t>(m.receiver)].rank == r && !m.last) again[r].push_back(m.region);
        for (auto& [r, regs] : again) queue.push_back({r, regs});
      }
      if (!s.done()) {
        std::fprintf(stderr, "scheduler did not finish for %d ranks\n", P);
        return 1;
      }
      double sum = 0;
      for (double t : times) sum += t;
      response_mean.push_back(sum / static_cast<double>(times.size()));
      response_max.push_back(*std::max_element(times.begin(), times.end()));
      messages = static_cast<int>(times.size());
    }
    std::printf("%8d %8d %14.3f %16.2f %16.2f %10d\n", P, regions, 1e3 * median(build), 1e6 * median(response_mean),
                1e6 * median(response_max), messages);
  }
  return 0;
}
