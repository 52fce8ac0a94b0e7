// What a compositor is told, as typed values parsed once by the command line (app/composite_flags)
// or set by a program: the wire (how pieces travel), each algorithm's parameters, and what the
// automatic choices price with. A compositor's validate() checks only what depends on the frame
// (the number of ranks, the image size, which rank holds an image).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "scrim/image/half.hpp"
#include "scrim/model/cost_model.hpp"

namespace scrim::composite {

// How pieces of images travel between ranks (docs/wire.md). Whatever the choice, blending is
// float32 and, with f32 pixels, exact.
enum class Encoding {
  dense,      // every pixel of the piece's rect, sent in place
  sparse,     // run lengths of active pixels (image/sparse_image.hpp), unless that is not smaller
  automatic,  // sparse where a sample of the piece's rows is mostly transparent, else dense
};
enum class Compression { none, lz4, zstd };

struct WireOptions {
  Encoding encoding = Encoding::dense;
  image::PixelFormat pixels = image::PixelFormat::f32;  // f16: halves on the wire (lossy, bounded)
  Compression compression = Compression::none;          // lossless, of what the encoding gives
  double sparse_below = 0.5;  // automatic: sparse when the sampled active fraction is below this
  bool plain() const {
    return encoding == Encoding::dense && pixels == image::PixelFormat::f32 && compression == Compression::none;
  }
};

// Whether this build has the codec (lz4 and zstd are found at configure time).
bool compression_available(Compression codec);

// TOD-Tree (ch. 4): regions r and tree arity k, given or chosen.
struct TodTreeOptions {
  enum class Choice { cost_model, edison };  // how r and k are chosen where not given
  int r = 0, k = 0;                          // 0: chosen
  Choice choice = Choice::cost_model;
  bool whole_regions = false;  // every rank sends whole regions, as published (--tod-dense)
  // Stage 1 reads the pixels of ranks on the same node where they lie, in a shared window,
  // instead of having MPI copy them (float32 uncompressed pieces; --tod-no-window: through MPI).
  bool node_window = true;
};

// DSRB (ch. 6) and its hybrid.
enum class DsrbScheduler {
  dedicated,  // a rank set aside for the scheduler, as published
  colocated,  // on the compositing rank expected to cover least
};
enum class DsrbCollectors {
  spread,     // a chain shorter than the regions collects region i on member i mod its length
  published,  // on its last member, as Alg. 5 writes it
};
struct DsrbOptions {
  int regions = 16;  // strips of what the ranks cover, each with its own depth chain
  DsrbScheduler scheduler = DsrbScheduler::dedicated;
  DsrbCollectors collectors = DsrbCollectors::spread;
  int group = 4;  // dsrb-tod: the most ready neighbours one grouped direct send merges
};

// How regions (TOD-Tree's strips, the radix family's pieces, DSRB's regions) are cut from what
// the ranks cover: into equal numbers of rows, or so that each carries about the same work — the
// area of the ranks' rects in its rows, or their pixels with alpha > 0 (counted while rendering,
// summed over the ranks; where a rank has no counts, the rects' area).
enum class Balance { rows, rects, active };

struct Options {
  std::vector<int> radix;  // radix-k factors; empty: IceT's choice (target k = 8)
  Balance balance = Balance::active;
  TodTreeOptions tod;
  DsrbOptions dsrb;
  WireOptions wire;
  bool keep_alpha = false;  // the final image keeps alpha even over an opaque background
  model::Machine machine = model::default_machine();  // α, β, γ for the automatic choices
  bool explain = false;  // auto: print each frame's choice and why (display rank, stderr)

  // The one check of the values themselves, with the command line's messages (throws Error):
  // app/composite_flags calls it once; a program that fills Options itself calls it too. What
  // depends on the frame (ranks, image size) is each compositor's validate().
  void check() const;
  // Every choice as integers, for checking that all ranks were given the same options.
  std::vector<int> fingerprint() const;
};

// The names the command line uses for each choice (--encoding, --compress, --tod-preset,
// --scheduler, --collectors), and the choice a name stands for.
template <typename E>
struct Names;
template <>
struct Names<Encoding> {
  static constexpr std::array<std::pair<Encoding, std::string_view>, 3> all{
      {{Encoding::dense, "dense"}, {Encoding::sparse, "sparse"}, {Encoding::automatic, "auto"}}};
};
template <>
struct Names<Compression> {
  static constexpr std::array<std::pair<Compression, std::string_view>, 3> all{
      {{Compression::none, "none"}, {Compression::lz4, "lz4"}, {Compression::zstd, "zstd"}}};
};
template <>
struct Names<image::PixelFormat> {
  static constexpr std::array<std::pair<image::PixelFormat, std::string_view>, 2> all{
      {{image::PixelFormat::f32, "f32"}, {image::PixelFormat::f16, "f16"}}};
};
template <>
struct Names<TodTreeOptions::Choice> {
  static constexpr std::array<std::pair<TodTreeOptions::Choice, std::string_view>, 2> all{
      {{TodTreeOptions::Choice::cost_model, "cost-model"}, {TodTreeOptions::Choice::edison, "edison"}}};
};
template <>
struct Names<Balance> {
  static constexpr std::array<std::pair<Balance, std::string_view>, 3> all{
      {{Balance::rows, "rows"}, {Balance::rects, "rects"}, {Balance::active, "active"}}};
};
template <>
struct Names<DsrbScheduler> {
  static constexpr std::array<std::pair<DsrbScheduler, std::string_view>, 2> all{
      {{DsrbScheduler::dedicated, "dedicated"}, {DsrbScheduler::colocated, "colocated"}}};
};
template <>
struct Names<DsrbCollectors> {
  static constexpr std::array<std::pair<DsrbCollectors, std::string_view>, 2> all{
      {{DsrbCollectors::spread, "spread"}, {DsrbCollectors::published, "published"}}};
};

template <typename E>
constexpr const char* name_of(E choice) {
  for (const auto& [value, name] : Names<E>::all)
    if (value == choice) return name.data();
  return "?";
}
template <typename E>
std::optional<E> from_name(std::string_view name) {
  for (const auto& [value, n] : Names<E>::all)
    if (n == name) return value;
  return std::nullopt;
}

}  // namespace scrim::composite
