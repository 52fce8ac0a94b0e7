// Blend kernels on premultiplied RGBA float32 pixels. Front-to-back *over*:
//   out = front + (1 − α_front) · back      (each of r, g, b, a)
// It is associative, not commutative: only images adjacent in visibility order may be combined.
// Every kernel takes a pixel count and runs on `threads` OpenMP threads (0: the OpenMP default).
#pragma once

#include <cstdint>

#include "scrim/image/image.hpp"

namespace scrim::image {

// out[i] = front[i] over back[i], n pixels. out may alias front or back.
void blend_over(const float* front, const float* back, float* out, int64_t n, int threads = 0);
// acc[i] = acc[i] over back[i]: accumulate an image that lies behind (front-to-back order).
void blend_under(float* acc, const float* back, int64_t n, int threads = 0);
// acc[i] = front[i] over acc[i]: accumulate an image that lies in front (back-to-front order).
void blend_in_front(float* acc, const float* front, int64_t n, int threads = 0);
// px[i] = px[i] over the opaque colour (r, g, b): the background, blended once at the end.
void blend_background(float* px, int64_t n, Rgba background, int threads = 0);
// rgb[i] = the colour of rgba[i] over the opaque background, alpha dropped (4 floats in, 3 out):
// a finished region that travels as colour only. The device's twin is gpu::Device::strip_alpha.
void strip_alpha(const float* rgba, float* rgb, int64_t n, Rgba background, int threads = 0);

// front over back for images of one screen; the result's rect bounds both rects.
Image over(const Image& front, const Image& back, int threads = 0);
// front over back, where front is the part of `front` inside `front_rect` and back the part of
// `back` inside `back_rect` (each inside its image's rect): in one pass, into a new image whose
// rect bounds both (zero where neither reaches).
Image over_parts(const Image& front, const Rect& front_rect, const Image& back, const Rect& back_rect, int threads = 0);
// acc = acc over back in place; acc's rect must contain back's rect.
void accumulate_under(Image& acc, const Image& back, int threads = 0);
// acc = front over acc in place; acc's rect must contain front's rect.
void accumulate_in_front(Image& acc, const Image& front, int threads = 0);
// Copies src's pixels into dst (dst's rect must contain src's rect).
void copy_into(Image& dst, const Image& src);

}  // namespace scrim::image
