#include "render_delay.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include <nlohmann/json.hpp>

#include "scrim/base/error.hpp"
#include "scrim/base/files.hpp"
#include "scrim/base/strings.hpp"

namespace scrim::app {

namespace {

constexpr const char* kForms = "none, uniform:MIN_MS,MAX_MS, skewed:FRACTION,MS, file:DELAYS.json, measured or model:MS";

std::pair<double, double> two_numbers(const std::string& spec, const std::string& text) {
  const std::vector<std::string> parts = split(text, ",");
  double v[2];
  if (parts.size() != 2) throw Error(cat("--render-delay '", spec, "' needs two numbers after the colon; use ", kForms));
  for (int i = 0; i < 2; ++i) {
    std::size_t used = 0;
    try {
      v[i] = std::stod(parts[static_cast<std::size_t>(i)], &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != parts[static_cast<std::size_t>(i)].size() || !std::isfinite(v[i]) || v[i] < 0)
      throw Error(cat("--render-delay '", spec, "': '", parts[static_cast<std::size_t>(i)], "' is not a non-negative number"));
  }
  return {v[0], v[1]};
}

// A simulated render longer than this is a typo, not an experiment (the benchmark would sleep it).
constexpr double kMaxDelayMs = 600000;

void check_delay(const std::string& spec, double ms) {
  if (!(ms <= kMaxDelayMs))
    throw Error(cat("--render-delay '", spec, "': a delay of ", ms, " ms is more than ", kMaxDelayMs,
                    " ms (10 minutes) that a benchmark frame may sleep; give milliseconds"));
}

}  // namespace

RenderDelay::RenderDelay(const std::string& spec, unsigned seed, double measured_s, double work)
    : spec_(spec), seed_(seed), measured_s_(measured_s), work_(work) {
  const std::size_t colon = spec.find(':');
  const std::string kind = spec.substr(0, colon), rest = colon == std::string::npos ? "" : spec.substr(colon + 1);
  if (spec == "none") return;
  if (spec == "measured") {
    if (measured_s < 0)
      throw Error("--render-delay measured takes each rank's render time of the partial images: use it with --source "
                  "render:VOLUME");
    kind_ = Kind::kMeasured;
    return;
  }
  if (kind == "model" && colon != std::string::npos) {
    a_ = parse_double(rest, cat("--render-delay ", spec, ": MS"));
    if (!(a_ >= 0)) throw Error(cat("--render-delay '", spec, "': MS must be a non-negative number of milliseconds"));
    check_delay(spec, a_);
    if (work < 0)
      throw Error(cat("--render-delay ", spec, " takes each brick's work from the volume: use it with --source "
                      "model:box|sphere|combustion"));
    kind_ = Kind::kModel;
    return;
  }
  if (kind == "uniform" && colon != std::string::npos) {
    std::tie(a_, b_) = two_numbers(spec, rest);
    if (a_ > b_) throw Error(cat("--render-delay '", spec, "': MIN_MS must not exceed MAX_MS"));
    check_delay(spec, b_);
    kind_ = Kind::kUniform;
    return;
  }
  if (kind == "skewed" && colon != std::string::npos) {
    std::tie(a_, b_) = two_numbers(spec, rest);
    if (a_ > 1) throw Error(cat("--render-delay '", spec, "': FRACTION is of the ranks, between 0 and 1"));
    check_delay(spec, b_);
    kind_ = Kind::kSkewed;
    return;
  }
  if (kind == "file" && !rest.empty()) {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(read_text_file(rest, "render delay file"));
    } catch (const nlohmann::json::exception& e) {
      throw Error(cat("render delay file '", rest, "' is not valid JSON: ", e.what()));
    }
    const bool per_frame = j.is_array() && !j.empty() && j[0].is_array();
    const nlohmann::json frames = per_frame ? j : nlohmann::json::array({j});
    for (const nlohmann::json& row : frames) {
      if (!row.is_array() || row.empty())
        throw Error(cat("render delay file '", rest, "' must hold a list of milliseconds per rank, or a list of such lists"));
      std::vector<double> ms;
      for (const nlohmann::json& v : row) {
        if (!v.is_number() || !(v.get<double>() >= 0))
          throw Error(cat("render delay file '", rest, "': every delay must be a non-negative number of milliseconds"));
        check_delay(spec, v.get<double>());
        ms.push_back(v.get<double>());
      }
      table_ms_.push_back(std::move(ms));
    }
    kind_ = Kind::kFile;
    return;
  }
  throw Error(cat("--render-delay '", spec, "' is not known; use ", kForms));
}

double RenderDelay::seconds(int frame, int rank, int ranks) const {
  // One generator per frame, drawn alike on every rank: each rank takes its own draw.
  std::mt19937 rng(seed_ * 2654435761u + static_cast<unsigned>(frame));
  switch (kind_) {
    case Kind::kNone:
      return 0;
    case Kind::kMeasured:
      return measured_s_;
    case Kind::kModel:
      return a_ * work_ / 1e3;
    case Kind::kUniform: {
      std::uniform_real_distribution<double> u(a_, b_);
      double mine = 0;
      for (int r = 0; r <= rank; ++r) mine = u(rng);
      return mine / 1e3;
    }
    case Kind::kSkewed: {
      std::vector<int> ranks_in_order(static_cast<std::size_t>(ranks));
      std::iota(ranks_in_order.begin(), ranks_in_order.end(), 0);
      std::shuffle(ranks_in_order.begin(), ranks_in_order.end(), rng);
      const int slow = static_cast<int>(std::lround(a_ * ranks));
      const auto end = ranks_in_order.begin() + slow;
      return std::find(ranks_in_order.begin(), end, rank) != end ? b_ / 1e3 : 0.0;
    }
    case Kind::kFile: {
      const std::vector<double>& row = table_ms_[static_cast<std::size_t>(frame) % table_ms_.size()];
      if (static_cast<std::size_t>(rank) >= row.size())
        throw Error(cat("--render-delay ", spec_, ": the file lists ", row.size(), " delays, but there are ", ranks, " ranks"));
      return row[static_cast<std::size_t>(rank)] / 1e3;
    }
  }
  return 0;
}

}  // namespace scrim::app
