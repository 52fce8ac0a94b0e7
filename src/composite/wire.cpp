#include "wire.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "compression.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/simulation.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/image/blend.hpp"

namespace scrim::composite {

using image::Image;
using image::PixelFormat;
using image::SparseImage;

namespace {

constexpr std::size_t kHeaderWords = 4;  // compressed messages: codec | padding bytes << 8, kind, raw words (2)
enum Kind : uint32_t { kDense = 0, kSparse = 1 };

int pixel_words(PixelFormat f) { return f == PixelFormat::f32 ? 4 : 2; }
std::size_t dense_words(const Rect& r, PixelFormat f) { return static_cast<std::size_t>(r.area()) * pixel_words(f); }

// The simulation's timing-only mode has no pixel values to encode: pieces travel dense, unless
// an active fraction below 1 is modelled (sim::active_fraction), and uncompressed in f32.
WireOptions effective(const WireOptions& wire) {
  if (!sim::timing_only()) return wire;
  WireOptions w;
  if (sim::active_fraction() < 1) w.encoding = wire.encoding;
  w.sparse_below = wire.sparse_below;
  return w;
}

// Timing-only, a modelled sparse piece: a run header a row, the active share of the pixels.
std::size_t modelled_sparse_words(const Rect& piece) {
  return 2 * static_cast<std::size_t>(piece.height()) +
         static_cast<std::size_t>(std::ceil(sim::active_fraction() * static_cast<double>(piece.area()))) * 4;
}

// The active fraction of `piece` from a sample of its rows: at least 8 of them (all when it
// has fewer), at most every 32nd — a few per cent of a pass, for a rule that needs one digit
// (on cold caches, as every frame's images are, even that shows: issue 12's benchmark).
double sampled_active_fraction(const Image& image, const Rect& piece) {
  return image::count_active(image, piece, std::clamp(piece.height() / 8, 1, 32)).fraction();
}

constexpr double kDenseEnough = 0.95;  // Encoding::sparse sends denser pieces dense

// The piece's rows as dense words in `format`, into `to`.
void put_dense(const Image& image, const Rect& piece, PixelFormat format, float* to) {
  const int w = piece.width();
  for (int y = piece.y0; y < piece.y1; ++y) {
    const float* row = image.row(y) + 4 * (piece.x0 - image.rect().x0);
    if (format == PixelFormat::f32)
      std::copy_n(row, 4 * w, to);
    else
      image::pack_halves(row, 4 * int64_t{w}, to);
    to += pixel_words(format) * w;
  }
}

}  // namespace

bool in_frame_runs_pay(double active, const model::Machine& m) {
  return m.gamma <= 0 || (m.beta + m.gamma) * (1 - active) > m.gamma;
}

bool choose_sparse(const Image& image, const Rect& piece, const WireOptions& requested,
                   const model::Machine* in_frame) {
  const WireOptions wire = effective(requested);
  if (piece.empty() || wire.encoding == Encoding::dense) return false;
  const double active = sampled_active_fraction(image, piece);
  if (wire.encoding == Encoding::automatic) return active < wire.sparse_below;
  // Under sparse, not a piece whose runs could save no more than a few per cent, nor one whose
  // encoding pass costs the frame more than its runs save: either would be slower than dense.
  return active < kDenseEnough && (!in_frame || in_frame_runs_pay(active, *in_frame));
}

std::optional<SparseImage> encode_runs(const Image& image, const WireOptions& wire, Stats& stats, int threads) {
  if (sim::timing_only() || !choose_sparse(image, image.rect(), wire)) return std::nullopt;
  Stopwatch clock;
  std::optional<SparseImage> runs = SparseImage::encode(image, image.rect(), PixelFormat::f32, SIZE_MAX, threads);
  stats.encode_seconds += clock.seconds();
  return runs;
}

std::optional<OutgoingPiece> final_runs(const Image& image, const Rect& rect, int channels, const Context& ctx,
                                        Stats& stats) {
  const WireOptions wire = effective(ctx.options.wire);
  if (rect.empty() || wire.encoding == Encoding::dense) return std::nullopt;
  // Under sparse as under automatic: runs of finished pixels only where the bytes they save take
  // longer to send than the display's extra work on them. Per pixel: β is a 4-word pixel's time
  // on the wire; the runs carry the active share.
  const model::Machine& m = ctx.options.machine;
  auto pays = [&](double active) { return m.beta / 4 * (channels - pixel_words(wire.pixels) * active) > m.gamma * (1 + active); };
  if (!pays(0)) return std::nullopt;  // not even an empty region would: no sample needed
  const double active = sampled_active_fraction(image, rect);
  if (active >= (wire.encoding == Encoding::sparse ? kDenseEnough : wire.sparse_below) || !pays(active)) return std::nullopt;
  WireOptions sparse = ctx.options.wire;
  sparse.encoding = Encoding::sparse;
  OutgoingPiece runs = encode_piece(image, rect, sparse, stats, ctx.threads);
  if (static_cast<int64_t>(runs.words().size()) >= int64_t{channels} * rect.area()) return std::nullopt;
  return runs;
}

OutgoingPiece encode_piece(const Image& image, const Rect& piece, const WireOptions& requested, Stats& stats, int threads,
                           const model::Machine* in_frame) {
  const WireOptions wire = effective(requested);
  OutgoingPiece out;
  const bool whole_rows = piece.empty() || (piece.x0 == image.rect().x0 && piece.x1 == image.rect().x1);
  if (wire.plain() && whole_rows) {  // in place, as always
    out.view_ = piece.empty() ? std::span<const float>() : std::span<const float>(image.row(piece.y0), dense_words(piece, PixelFormat::f32));
    return out;
  }
  Stopwatch clock;
  const std::size_t dense = dense_words(piece, wire.pixels);
  if (sim::timing_only()) {  // a modelled sparse piece: its size, and the scan charged
    if (choose_sparse(image, piece, wire, in_frame) && modelled_sparse_words(piece) < dense) {
      // Its words: garbage, as every pixel here, so the image's own rows from the piece's first
      // on (there are at least that many) — no buffer to allocate, which at thousands of ranks
      // is the kernel mapping and writing back SMPI's shared block, piece after piece.
      out.view_ = std::span<const float>(image.row(piece.y0), modelled_sparse_words(piece));
      sim::charge_blend(piece.area() / 2);  // scanning every pixel, copying the active ones
    } else {
      out.view_ = std::span<const float>(image.row(piece.y0), dense);
    }
    return out;
  }
  std::optional<SparseImage> sparse;
  if (choose_sparse(image, piece, wire, in_frame))
    sparse = SparseImage::encode(image, piece, wire.pixels, dense - 1, threads);  // strictly smaller, or dense
  const std::size_t raw_words = sparse ? sparse->words().size() : dense;
  if (wire.compression == Compression::none) {
    if (sparse) {
      out.owned_ = std::move(*sparse).release_words();
    } else if (wire.pixels == PixelFormat::f32 && whole_rows) {
      out.view_ = std::span<const float>(image.row(piece.y0), dense);
      stats.encode_seconds += clock.seconds();
      return out;
    } else {
      out.owned_ = AlignedBuffer<float>(std::max<std::size_t>(dense, 1));
      put_dense(image, piece, wire.pixels, out.owned_.data());
    }
    out.used_ = raw_words;
    stats.encode_seconds += clock.seconds();
    return out;
  }
  // Compressed: the raw words (sparse runs, or the dense rect packed), then the codec over them;
  // stored as they are when the codec does not make them smaller.
  AlignedBuffer<float> dense_copy;
  std::span<const float> raw;
  if (sparse) {
    raw = sparse->words();
  } else if (wire.pixels == PixelFormat::f32 && whole_rows) {
    raw = std::span<const float>(image.row(piece.y0), dense);
  } else {
    dense_copy = AlignedBuffer<float>(std::max<std::size_t>(dense, 1));
    put_dense(image, piece, wire.pixels, dense_copy.data());
    raw = std::span<const float>(dense_copy.data(), dense);
  }
  const std::size_t raw_bytes = raw.size_bytes();
  const std::size_t bound = std::max(compress_bound(wire.compression, raw_bytes), raw_bytes);
  out.owned_ = AlignedBuffer<float>(kHeaderWords + (bound + 3) / 4);
  std::span<std::byte> payload(reinterpret_cast<std::byte*>(out.owned_.data() + kHeaderWords), bound);
  std::size_t written = compress(wire.compression, std::as_bytes(raw), payload);
  uint32_t codec = static_cast<uint32_t>(wire.compression);
  if (written >= raw_bytes) {  // incompressible: stored
    std::memcpy(payload.data(), raw.data(), raw_bytes);
    written = raw_bytes;
    codec = static_cast<uint32_t>(Compression::none);
  }
  const uint64_t words = raw.size();
  const uint32_t padding = static_cast<uint32_t>((4 - written % 4) % 4);  // bytes after the payload in its last word
  out.owned_[0] = std::bit_cast<float>(codec | (padding << 8));
  out.owned_[1] = std::bit_cast<float>(sparse ? kSparse : kDense);
  out.owned_[2] = std::bit_cast<float>(static_cast<uint32_t>(words & 0xffffffffu));
  out.owned_[3] = std::bit_cast<float>(static_cast<uint32_t>(words >> 32));
  out.used_ = kHeaderWords + (written + 3) / 4;
  stats.encode_seconds += clock.seconds();
  return out;
}

// The slice of the image's runs (ctx.encoded) that is `piece`, when there is one to send and it
// is smaller than the dense rows: under a sparse or automatic encoding, f32, uncompressed (the
// runs cost the frame nothing, so a smaller slice is always the better message).
std::optional<std::span<const float>> encoded_slice(const Context& ctx, const Image& image, const Rect& piece) {
  const WireOptions& wire = ctx.options.wire;
  const SparseImage* runs = ctx.encoded.runs;
  if (!runs || ctx.encoded.of != &image || sim::timing_only() || wire.encoding == Encoding::dense ||
      wire.pixels != PixelFormat::f32 || wire.compression != Compression::none)
    return std::nullopt;
  if (piece.x0 != runs->rect().x0 || piece.x1 != runs->rect().x1 || intersect(piece, runs->rect()) != piece)
    return std::nullopt;
  const std::span<const float> words = runs->rows(piece.y0, piece.y1);
  if (words.size() >= dense_words(piece, PixelFormat::f32)) return std::nullopt;
  return words;
}

bool runs_beat_in_place(const Context& ctx, const Image& image, const Rect& piece) {
  const std::optional<std::span<const float>> slice = encoded_slice(ctx, image, piece);
  if (!slice) return false;
  const model::Machine& m = ctx.options.machine;
  if (m.gamma <= 0) return true;
  const double share = static_cast<double>(slice->size()) / static_cast<double>(dense_words(piece, PixelFormat::f32));
  return (m.beta + m.gamma) * share < m.gamma;
}

void Outbox::send(const Image& image, const Rect& piece, int to, int tag) {
  if (piece.empty()) return;
  if (std::optional<std::span<const float>> slice = encoded_slice(ctx_, image, piece)) {
    OutgoingPiece out;
    out.view_ = *slice;
    pieces_.push_back(std::move(out));
  } else {
    pieces_.push_back(encode_piece(image, piece, ctx_.options.wire, stats_, ctx_.threads, &ctx_.options.machine));
  }
  const std::span<const float> words = pieces_.back().words();
  requests_.push_back(comm::Request::send(*ctx_.comm, words, to, tag));
  stats_.bytes_sent += static_cast<int64_t>(words.size_bytes());
  stats_.dense_bytes_sent += 16 * piece.area();
  ++stats_.messages_sent;
}

void Outbox::send(const SparseImage& sparse, int to, int tag) {
  if (sparse.rect().empty()) return;
  const WireOptions& wire = ctx_.options.wire;
  const bool as_is = sparse.format() == PixelFormat::f32 && wire.pixels == PixelFormat::f32 &&
                     wire.compression == Compression::none && wire.encoding != Encoding::dense &&
                     sparse.words().size() < dense_words(sparse.rect(), PixelFormat::f32);
  if (!as_is) {
    Stopwatch clock;
    keep_.push_back(sparse.to_dense());
    stats_.encode_seconds += clock.seconds();
    return send(keep_.back(), keep_.back().rect(), to, tag);
  }
  OutgoingPiece out;
  out.view_ = sparse.words();
  pieces_.push_back(std::move(out));
  requests_.push_back(comm::Request::send(*ctx_.comm, sparse.words(), to, tag));
  stats_.bytes_sent += static_cast<int64_t>(sparse.words().size_bytes());
  stats_.dense_bytes_sent += 16 * sparse.rect().area();
  ++stats_.messages_sent;
}

void Outbox::wait_all() {
  comm::wait_all(requests_);
  requests_.clear();
  pieces_.clear();
  keep_.clear();
}

IncomingPiece::IncomingPiece(const Context& ctx, const Rect& rect)
    : width_(ctx.width), height_(ctx.height), rect_(rect), wire_(effective(ctx.options.wire)) {
  if (rect.empty()) return;
  std::size_t capacity = dense_words(rect, wire_.pixels);
  if (wire_.compression != Compression::none) capacity += kHeaderWords;
  buffer_ = AlignedBuffer<float>(capacity, AlignedBuffer<float>::Pixels{});
}

comm::Request IncomingPiece::receive(int from, int tag, const Context& ctx, Stats& stats) {
  if (rect_.empty()) return {};
  ++stats.messages_received;
  return comm::Request::receive(*ctx.comm, buffer_.span(), from, tag);
}

Piece IncomingPiece::take(Stats& stats) {
  Piece piece;
  if (rect_.empty()) {
    piece.dense = Image(width_, height_, Rect{}, Image::Uninitialised{});
    return piece;
  }
  if (wire_.plain()) {
    stats.bytes_received += static_cast<int64_t>(buffer_.span().size_bytes());
    piece.dense = Image(width_, height_, rect_, std::move(buffer_));
    return piece;
  }
  SCRIM_CHECK(words_ >= 0);
  stats.bytes_received += 4 * words_;
  Stopwatch clock;
  const std::size_t dense = dense_words(rect_, wire_.pixels);
  if (sim::timing_only()) {  // garbage pixels: a dense image of them, blended at the modelled share
    const bool modelled_sparse = static_cast<std::size_t>(words_) < dense;
    piece.dense = Image(width_, height_, rect_, Image::Uninitialised{});
    piece.sim_active = modelled_sparse ? sim::active_fraction() : 1.0;
    return piece;
  }
  AlignedBuffer<float> raw;
  std::size_t raw_words = static_cast<std::size_t>(words_);
  bool sparse = raw_words < dense;
  if (wire_.compression == Compression::none) {
    raw = std::move(buffer_);
  } else {
    if (raw_words < kHeaderWords) throw InternalError(cat("a compressed piece for ", rect_, " has no header"));
    const uint32_t first = std::bit_cast<uint32_t>(buffer_[0]);
    const auto codec = static_cast<Compression>(first & 0xffu);
    const std::size_t padding = first >> 8;
    sparse = std::bit_cast<uint32_t>(buffer_[1]) == kSparse;
    raw_words = std::bit_cast<uint32_t>(buffer_[2]) | (uint64_t{std::bit_cast<uint32_t>(buffer_[3])} << 32);
    if (raw_words > dense || (!sparse && raw_words != dense))
      throw InternalError(cat("a compressed piece for ", rect_, " says it holds ", raw_words, " words"));
    raw = AlignedBuffer<float>(std::max<std::size_t>(raw_words, 1), AlignedBuffer<float>::Pixels{});
    const std::size_t payload_bytes = 4 * (static_cast<std::size_t>(words_) - kHeaderWords);
    if (padding > 3 || padding > payload_bytes) throw InternalError(cat("a compressed piece for ", rect_, " has a bad header"));
    const std::span<const std::byte> payload =
        std::as_bytes(buffer_.span().subspan(kHeaderWords)).first(payload_bytes - padding);
    const std::span<std::byte> into = std::as_writable_bytes(raw.span().first(raw_words));
    if (codec == Compression::none) {
      if (payload.size() != into.size()) throw InternalError(cat("a stored piece for ", rect_, " has the wrong size"));
      std::memcpy(into.data(), payload.data(), into.size());
    } else {
      decompress(codec, payload, into);
    }
    buffer_ = AlignedBuffer<float>();
  }
  if (sparse) {
    piece.is_sparse = true;
    piece.sparse = SparseImage::from_words(width_, height_, rect_, wire_.pixels, std::move(raw), raw_words);
    if (wire_.pixels != PixelFormat::f32) piece.sparse = piece.sparse.to_f32();
  } else if (wire_.pixels == PixelFormat::f32) {
    piece.dense = Image(width_, height_, rect_, std::move(raw));
  } else {
    piece.dense = Image(width_, height_, rect_, Image::Uninitialised{});
    image::unpack_halves(raw.data(), 2 * static_cast<int64_t>(dense), piece.dense.floats().data());
  }
  stats.encode_seconds += clock.seconds();
  return piece;
}

Piece wait_and_take(comm::Request& request, IncomingPiece& piece, Stats& stats) {
  int64_t words = 0;
  request.wait(&words);
  piece.arrived(words);
  return piece.take(stats);
}

void accumulate_under(Image& acc, const Piece& back, int threads) {
  if (back.empty()) return;
  if (sim::timing_only() && back.sim_active < 1)
    return sim::charge_blend(static_cast<int64_t>(back.sim_active * static_cast<double>(back.rect().area())));
  if (back.is_sparse)
    image::accumulate_under(acc, back.sparse, threads);
  else
    image::accumulate_under(acc, back.dense, threads);
}

void accumulate_in_front(Image& acc, const Piece& front, int threads) {
  if (front.empty()) return;
  if (sim::timing_only() && front.sim_active < 1)
    return sim::charge_blend(static_cast<int64_t>(front.sim_active * static_cast<double>(front.rect().area())));
  if (front.is_sparse)
    image::accumulate_in_front(acc, front.sparse, threads);
  else
    image::accumulate_in_front(acc, front.dense, threads);
}

void copy_into(Image& acc, const Piece& piece) {
  if (piece.empty()) return;
  if (piece.is_sparse)
    image::copy_into(acc, piece.sparse);
  else
    image::copy_into(acc, piece.dense);
}

}  // namespace scrim::composite
