// Which pieces the wire sends as runs (wire.hpp): under sparse, a piece whose runs would be
// encoded inside the frame goes as runs only where the machine's model says the pass pays for
// itself; runs sliced from those made while rendering cost the frame nothing and are not priced.
// Between ranks of one node, a piece is read in place unless a slice of such runs costs less.
#include <gtest/gtest.h>

#include "scrim/image/image.hpp"
#include "wire.hpp"

namespace scrim::composite {
namespace {

using image::Image;

// A width × height image whose first `active` of every row's pixels are opaque grey.
Image share_active(int width, int height, double active) {
  Image im(width, height, Rect{0, 0, width, height});
  const int n = static_cast<int>(active * width);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < n; ++x) {
      float* p = im.row(y) + 4 * x;
      p[0] = p[1] = p[2] = 0.5f, p[3] = 1.0f;
    }
  return im;
}

TEST(WireChoice, RunsPayInsideTheFrameBelowTheModelsShare) {
  const model::Machine shared = model::default_machine();  // β ≈ γ: pays below about half active
  const model::Machine network{1e-6, 1.06e-8, 3.26e-9, "a TCP network (β ≈ 3.3 γ)"};  // pays below ~0.77
  EXPECT_TRUE(in_frame_runs_pay(0.3, shared));
  EXPECT_FALSE(in_frame_runs_pay(0.7, shared));
  EXPECT_TRUE(in_frame_runs_pay(0.7, network));
  EXPECT_FALSE(in_frame_runs_pay(0.9, network));
  EXPECT_TRUE(in_frame_runs_pay(0.9, model::Machine{}));  // no figures: as before the rule
}

TEST(WireChoice, SparseEncodesInsideTheFrameOnlyWhereItPays) {
  const int w = 200, h = 64;
  const Rect all{0, 0, w, h};
  WireOptions sparse;
  sparse.encoding = Encoding::sparse;
  WireOptions automatic;
  automatic.encoding = Encoding::automatic;
  const model::Machine shared = model::default_machine();
  const model::Machine edison = model::edison();
  const Image mostly = share_active(w, h, 0.7), few = share_active(w, h, 0.3);
  // Not priced (runs sliced, or the caller's own choice): sparse sends both as runs.
  EXPECT_TRUE(choose_sparse(mostly, all, sparse));
  EXPECT_TRUE(choose_sparse(few, all, sparse));
  // Encoded inside the frame: over shared memory the 70 % piece goes dense, on Edison as runs.
  EXPECT_FALSE(choose_sparse(mostly, all, sparse, &shared));
  EXPECT_TRUE(choose_sparse(mostly, all, sparse, &edison));
  EXPECT_TRUE(choose_sparse(few, all, sparse, &shared));
  // Automatic keeps its threshold (0.5), priced or not.
  EXPECT_FALSE(choose_sparse(mostly, all, automatic, &edison));
  EXPECT_TRUE(choose_sparse(few, all, automatic, &shared));
  // And what is sent says so: the dense piece's words, or fewer.
  Stats stats;
  EXPECT_EQ(encode_piece(mostly, all, sparse, stats, 1, &shared).words().size(), std::size_t{4} * w * h);
  EXPECT_LT(encode_piece(mostly, all, sparse, stats, 1, &edison).words().size(), std::size_t{4} * w * h);
}

// Read in place on the node, or runs all the same: only a slice of the runs made with the image,
// and only where copying and blending its share costs less than blending everything in place.
TEST(WireChoice, RunsBeatReadingInPlaceOnlyWhenSlicedAndSparseEnough) {
  const int w = 200, h = 64;
  const Rect all{0, 0, w, h}, rows{0, 8, w, 40};
  const Image mostly = share_active(w, h, 0.7), few = share_active(w, h, 0.2);
  const image::SparseImage mostly_runs = *image::SparseImage::encode(mostly, all, image::PixelFormat::f32, SIZE_MAX, 1);
  const image::SparseImage few_runs = *image::SparseImage::encode(few, all, image::PixelFormat::f32, SIZE_MAX, 1);
  Context ctx;
  ctx.width = w;
  ctx.height = h;
  ctx.options.wire.encoding = Encoding::sparse;
  ctx.options.machine = model::default_machine();  // β ≈ γ: runs below about half active
  EXPECT_FALSE(runs_beat_in_place(ctx, few, rows));  // no runs made beforehand: in place
  ctx.encoded = {&few, &few_runs};
  EXPECT_TRUE(runs_beat_in_place(ctx, few, rows));
  EXPECT_FALSE(runs_beat_in_place(ctx, mostly, rows));  // the runs describe another image
  ctx.encoded = {&mostly, &mostly_runs};
  EXPECT_FALSE(runs_beat_in_place(ctx, mostly, rows));  // 70 % active: in place
  ctx.options.wire.encoding = Encoding::dense;
  ctx.encoded = {&few, &few_runs};
  EXPECT_FALSE(runs_beat_in_place(ctx, few, rows));  // dense never sends runs
}

}  // namespace
}  // namespace scrim::composite
