// How pieces of images travel (composite-internal; docs/wire.md): every compositor sends the part
// of an image inside a rect through an Outbox and receives it into an IncomingPiece, so that the
// encoding (dense rect, run-length sparse, chosen per piece), the pixel format (f32, f16) and the
// compression (none, lz4, zstd) are one choice for all of them.
//
// Messages carry no header unless compressed: every receiver knows the rect of each piece it
// gets, so a message of exactly the dense size is the dense rect and a shorter one is its runs
// (sparse is sent only when strictly smaller). The plain case — dense float32, uncompressed — is
// what the compositors always did: the image's rows are sent in place and received in place.
// Compressed messages start with a 4-word header: codec, kind (dense or sparse), raw words.
#pragma once

#include <deque>
#include <optional>
#include <span>
#include <vector>

#include "scrim/comm/request.hpp"
#include "scrim/composite/compositor.hpp"
#include "scrim/image/sparse_image.hpp"

namespace scrim::composite {

// A piece after it arrived and was decoded: float32, dense or sparse.
struct Piece {
  image::Image dense;
  image::SparseImage sparse;
  bool is_sparse = false;
  double sim_active = 1;  // timing-only: the modelled active share it is blended at
  const Rect& rect() const { return is_sparse ? sparse.rect() : dense.rect(); }
  bool empty() const { return rect().empty(); }
  // The pixels as a dense image (runs laid out; a dense piece is moved out).
  image::Image take_dense() { return is_sparse ? sparse.to_dense() : std::move(dense); }
};
// The accumulator's rect contains the piece's.
void accumulate_under(image::Image& acc, const Piece& back, int threads);     // acc = acc over back
void accumulate_in_front(image::Image& acc, const Piece& front, int threads);  // acc = front over acc
void copy_into(image::Image& acc, const Piece& piece);

// One encoded piece ready to send: a view of the image's rows, or words of its own.
class OutgoingPiece {
 public:
  std::span<const float> words() const { return owned_.size() ? std::span<const float>(owned_.data(), used_) : view_; }

 private:
  friend OutgoingPiece encode_piece(const image::Image&, const Rect&, const WireOptions&, Stats&, int,
                                    const model::Machine*);
  friend class Outbox;
  std::span<const float> view_;
  AlignedBuffer<float> owned_;
  std::size_t used_ = 0;
};
// Whether `piece` of `image` goes sparse under `wire`: under automatic when the sampled active
// share is below wire.sparse_below, under sparse unless it is nearly dense (≥ 95 %) — and, with
// `in_frame` (the piece's runs would be encoded inside the frame, not sliced from runs made while
// rendering), only where that machine's model says the encoding pass pays for itself
// (`in_frame_runs_pay`).
bool choose_sparse(const image::Image& image, const Rect& piece, const WireOptions& wire,
                   const model::Machine* in_frame = nullptr);
// Whether encoding runs inside the frame pays at `active` share: the pass costs about a blend's
// time a pixel (γ); every transparent pixel then saves its time on the wire (β) and its blend at
// the receiver (γ). Over shared memory (β ≈ γ) that is below about half active, on a network
// (β ≫ γ) nearly always. Without figures (γ = 0) it is taken to pay.
bool in_frame_runs_pay(double active, const model::Machine& m);
// The whole of `image` as f32 runs where `wire` sends it sparse and runs are smaller (for
// compositors that merge runs with runs, as IceT does); nothing in the simulation's timing-only
// mode, whose pixels are garbage and whose sparse pieces are modelled on the wire.
std::optional<image::SparseImage> encode_runs(const image::Image& image, const WireOptions& wire, Stats& stats,
                                             int threads = 1);
// The part of `image` inside `piece` (rows of the image's rect, or any sub-rect of whole rows);
// runs are encoded on up to `threads` threads; `in_frame` as for choose_sparse.
OutgoingPiece encode_piece(const image::Image& image, const Rect& piece, const WireOptions& wire, Stats& stats,
                           int threads = 1, const model::Machine* in_frame = nullptr);
// A finished region — `rect` of a blend buffer, before the background — as the wire's pieces,
// when they should go to the display instead of the finished pixels (`channels` floats a pixel,
// which land there in place with no work): under sparse or automatic only where the sample is
// sparse (automatic's threshold; under sparse, not nearly dense) and the cost model (ctx.options.machine) says the
// bytes saved take longer to send than the display's extra work on them, which is on the
// critical path: laying the region out over the background and blending the runs, about
// (1 + active share) blends a pixel. Over shared memory (β ≈ γ) that is never; on a network
// (Edison: β ≈ 230 γ) below about three quarters active.
std::optional<OutgoingPiece> final_runs(const image::Image& image, const Rect& rect, int channels, const Context& ctx,
                                        Stats& stats);

// Between ranks of one node that read each other's pixels in place (TOD-Tree's node window):
// whether `piece` of `image` should travel as runs all the same. Only a slice of the runs made with
// the image can (encoding inside the frame costs about a blend a pixel, what reading in place
// costs in all), and only where copying and blending its share of the pixels costs less than
// blending all of them where they lie: (β + γ)·share < γ. Without figures (γ = 0), runs.
bool runs_beat_in_place(const Context& ctx, const image::Image& image, const Rect& piece);

// Sends pieces and keeps what they send alive until every send has finished.
class Outbox {
 public:
  Outbox(const Context& ctx, Stats& stats) : ctx_(ctx), stats_(stats) {}
  // Encodes the part of `image` inside `piece` and sends it to rank `to` (a slice of ctx.encoded's
  // runs where they describe `image` and the slice is the smaller message); an empty piece is not sent.
  void send(const image::Image& image, const Rect& piece, int to, int tag);
  // A sparse image as it is (f32 runs, uncompressed, smaller than dense), else re-encoded; it must
  // outlive the send.
  void send(const image::SparseImage& sparse, int to, int tag);
  void wait_all();

 private:
  const Context& ctx_;
  Stats& stats_;
  std::vector<OutgoingPiece> pieces_;
  std::vector<comm::Request> requests_;
  std::deque<image::Image> keep_;  // dense copies of sparse images re-encoded for sending
};

// The receiving end of one piece of known rect: post receive(), wait, then take().
class IncomingPiece {
 public:
  IncomingPiece() = default;
  IncomingPiece(const Context& ctx, const Rect& rect);
  const Rect& rect() const { return rect_; }
  // Posts the receive (nothing for an empty rect) and counts what may arrive in `stats`.
  comm::Request receive(int from, int tag, const Context& ctx, Stats& stats);
  // The piece, once `words` words arrived (IncomingPiece::arrived records them from a wait).
  Piece take(Stats& stats);
  void arrived(int64_t words) { words_ = words; }
  // Where the words go: for a message received elsewhere and copied here before arrived().
  std::span<float> buffer() { return buffer_.span(); }

 private:
  int width_ = 0, height_ = 0;
  Rect rect_;
  WireOptions wire_;
  AlignedBuffer<float> buffer_;
  int64_t words_ = -1;
};

// Waits for one piece's request and takes it.
Piece wait_and_take(comm::Request& request, IncomingPiece& piece, Stats& stats);

}  // namespace scrim::composite
