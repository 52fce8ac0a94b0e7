#include "scrim/render/gl_ray_caster.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <type_traits>
#include <vector>

#include "gl_context.hpp"
#include "gl_shaders.hpp"
#include "lattice.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/render/classification.hpp"

namespace scrim::render {

namespace {

// The shader's Ray (std430: a vec3 and a 4-byte scalar share 16 bytes).
struct GpuRay {
  float g0[3];
  int32_t first;
  float dg[3];
  int32_t last;
  float light[3];
  float pad;
};
static_assert(sizeof(GpuRay) == 48);

constexpr int kGroup = 8;  // the shader's local size, in x and in y

// GL names deleted when the scope ends (inside a GlContext::Scope).
struct Buffers {
  GLuint names[3] = {0, 0, 0};
  GLuint texture = 0;
  ~Buffers() {
    glDeleteTextures(1, &texture);
    glDeleteBuffers(3, names);
  }
};

GLuint make_texture(GLenum target) {
  GLuint name = 0;
  glGenTextures(1, &name);
  glBindTexture(target, name);
  glTexParameteri(target, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(target, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  return name;
}

int32_t to_int32(int64_t k) {
  if (k < std::numeric_limits<int32_t>::min() || k > std::numeric_limits<int32_t>::max())
    throw Error(cat("a ray's sample index ", k, " exceeds the GL ray caster's 32-bit range; move the camera closer"));
  return static_cast<int32_t>(k);
}

}  // namespace

struct GlRayCaster::Impl {
  std::shared_ptr<GlContext> context;
  const volume::Volume& data;
  Box3d owned;
  scene::RenderSettings settings;
  RayCaster rays;  // sets up every pixel's ray exactly as the CPU caster does
  ClassificationTable table;
  std::vector<float> specular;
  GLuint program = 0, voxels = 0, classification = 0, specular_power = 0;
  mutable std::unique_ptr<Buffers> resident;  // render_resident's buffers, until the next render

  Impl(const volume::Volume& d, const Box3d& o, const scene::TransferFunction& tf, const scene::RenderSettings& s)
      : context(GlContext::shared()),
        data(d),
        owned(o),
        settings(s),
        rays(d, o, tf, without_skipping(s)),
        table(tf, rays.step_world(),
              s.opacity_unit_distance.value_or(min_component(d.grid().spacing))) {
    specular.resize(kSpecularEntries);
    for (int i = 0; i < kSpecularEntries; ++i)
      specular[static_cast<std::size_t>(i)] =
          static_cast<float>(std::pow(static_cast<double>(i) / (kSpecularEntries - 1), s.lighting.specular_power));
    GlContext::Scope scope(*context);
    const std::string source = cat("#version 430 core\n#define SCRIM_NATIVE_FMA ", context->fused_fma() ? 1 : 0, "\n",
                                   kGlRayCastShader);
    program = context->program(source, "GL ray caster");
    try {
      upload();
    } catch (...) {
      release();
      throw;
    }
  }
  ~Impl() {
    GlContext::Scope scope(*context);
    resident.reset();
    release();
  }

  static scene::RenderSettings without_skipping(scene::RenderSettings s) {
    s.empty_space_skipping = false;  // the GL path samples every lattice point: no macro cells
    return s;
  }

  void release() {
    const GLuint textures[] = {voxels, classification, specular_power};
    glDeleteTextures(3, textures);
    voxels = classification = specular_power = 0;
  }

  // The table, the specular powers and the brick's voxels as float (what the CPU's lerps see).
  void upload() {
    classification = make_texture(GL_TEXTURE_1D);
    glTexStorage1D(GL_TEXTURE_1D, 1, GL_RGBA32F, ClassificationTable::kEntries);
    glTexSubImage1D(GL_TEXTURE_1D, 0, 0, ClassificationTable::kEntries, GL_RGBA, GL_FLOAT, table.entry_floats());
    specular_power = make_texture(GL_TEXTURE_1D);
    glTexStorage1D(GL_TEXTURE_1D, 1, GL_R32F, kSpecularEntries);
    glTexSubImage1D(GL_TEXTURE_1D, 0, 0, kSpecularEntries, GL_RED, GL_FLOAT, specular.data());
    glBindTexture(GL_TEXTURE_1D, 0);
    // A rank that owns nothing may hold no voxels (and renders an empty rect).
    const Vec3i n = data.extent();
    if (n.x > 0 && n.y > 0 && n.z > 0) upload_voxels(n);
    check_gl("uploading the brick");
  }

  void upload_voxels(const Vec3i& n) {
    const GLint limit = context->max_3d_texture_size();
    if (n.x > limit || n.y > limit || n.z > limit)
      throw Error(cat("the brick's data ", data.region(), " is larger than this OpenGL device's 3-D textures (",
                      limit, " voxels a side, ", context->description(), "); split the volume into more bricks"));
    voxels = make_texture(GL_TEXTURE_3D);
    glTexStorage3D(GL_TEXTURE_3D, 1, GL_R32F, static_cast<GLsizei>(n.x), static_cast<GLsizei>(n.y),
                   static_cast<GLsizei>(n.z));
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
    glPixelStorei(GL_UNPACK_IMAGE_HEIGHT, 0);
    volume::dispatch(data.type(), [&](auto t) {
      using T = decltype(t);
      const int64_t slice = n.x * n.y;
      if constexpr (std::is_same_v<T, float>) {
        glTexSubImage3D(GL_TEXTURE_3D, 0, 0, 0, 0, static_cast<GLsizei>(n.x), static_cast<GLsizei>(n.y),
                        static_cast<GLsizei>(n.z), GL_RED, GL_FLOAT, data.data<float>());
      } else {
        // Slabs of about 16 Mi voxels: no full float copy of a large brick.
        const int64_t slab = std::max<int64_t>(1, (int64_t{1} << 24) / std::max<int64_t>(slice, 1));
        std::vector<float> converted(static_cast<std::size_t>(std::min(slab, n.z) * slice));
        const T* in = data.data<T>();
        for (int64_t z = 0; z < n.z; z += slab) {
          const int64_t depth = std::min(slab, n.z - z);
          for (int64_t i = 0; i < depth * slice; ++i)
            converted[static_cast<std::size_t>(i)] = static_cast<float>(in[z * slice + i]);
          glTexSubImage3D(GL_TEXTURE_3D, 0, 0, 0, static_cast<GLint>(z), static_cast<GLsizei>(n.x),
                          static_cast<GLsizei>(n.y), static_cast<GLsizei>(depth), GL_RED, GL_FLOAT, converted.data());
        }
      }
    });
    glBindTexture(GL_TEXTURE_3D, 0);
  }

  void set_uniforms() const {
    const volume::Grid& grid = data.grid();
    const Box3i& region = data.region();
    auto at = [&](const char* name) { return glGetUniformLocation(program, name); };
    glUniform3i(at("region_lo"), static_cast<GLint>(region.lo.x), static_cast<GLint>(region.lo.y),
                static_cast<GLint>(region.lo.z));
    glUniform3i(at("last_cell"), static_cast<GLint>(grid.dims.x - 2), static_cast<GLint>(grid.dims.y - 2),
                static_cast<GLint>(grid.dims.z - 2));
    glUniform3f(at("grid_max"), static_cast<float>(grid.dims.x - 1), static_cast<float>(grid.dims.y - 1),
                static_cast<float>(grid.dims.z - 1));
    glUniform3f(at("inv_two_spacing"), static_cast<float>(0.5 / grid.spacing.x), static_cast<float>(0.5 / grid.spacing.y),
                static_cast<float>(0.5 / grid.spacing.z));
    glUniform1f(at("table_scale"), table.scale());
    glUniform1f(at("table_offset"), table.offset());
    glUniform1i(at("table_last"), ClassificationTable::kEntries - 1);
    glUniform1f(at("min_transmittance"),
                settings.ert_threshold >= 1 ? -1.0f : static_cast<float>(1 - settings.ert_threshold));
    glUniform1i(at("shade"), settings.shade ? 1 : 0);
    glUniform1f(at("ambient"), static_cast<float>(settings.lighting.ambient));
    glUniform1f(at("diffuse"), static_cast<float>(settings.lighting.diffuse));
    glUniform1f(at("specular"), static_cast<float>(settings.lighting.specular));
  }

  // Renders the rows [y0, y1) of `rays_of`'s rect into `out` (or, with no `out`, leaves them in
  // the texture buffer, whose buffers it returns), adding its rays, samples and early
  // terminations to `stats`.
  std::unique_ptr<Buffers> render_band(const RayTable& rays_of, int y0, int y1, image::Image* out, RenderStats& stats) const {
    const Rect& rect = rays_of.rect;
    const int width = rect.width(), height = y1 - y0;
    const std::size_t count = static_cast<std::size_t>(int64_t{width} * height);
    std::vector<GpuRay> gpu(count);
    const std::size_t base = static_cast<std::size_t>(int64_t{y0 - rect.y0} * width);
    for (std::size_t i = 0; i < count; ++i) {
      const PixelRay& p = rays_of.rays[base + i];
      GpuRay& g = gpu[i];
      for (int a = 0; a < 3; ++a) {
        g.g0[a] = p.g0[a];
        g.dg[a] = p.dg[a];
        g.light[a] = p.light[a];
      }
      g.pad = 0;
      if (p.first <= p.last) {
        g.first = to_int32(p.first);
        g.last = to_int32(p.last);
        ++stats.rays;
      } else {
        g.first = 1;
        g.last = 0;
      }
    }
    auto kept = std::make_unique<Buffers>();
    Buffers& b = *kept;
    glGenBuffers(3, b.names);
    const GLuint ray_buffer = b.names[0], count_buffer = b.names[1], image_buffer = b.names[2];
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, ray_buffer);
    glBufferData(GL_SHADER_STORAGE_BUFFER, static_cast<GLsizeiptr>(count * sizeof(GpuRay)), gpu.data(), GL_STREAM_DRAW);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, ray_buffer);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, count_buffer);
    glBufferData(GL_SHADER_STORAGE_BUFFER, static_cast<GLsizeiptr>(count * sizeof(uint32_t)), nullptr, GL_STREAM_READ);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, count_buffer);
    glBindBuffer(GL_TEXTURE_BUFFER, image_buffer);
    glBufferData(GL_TEXTURE_BUFFER, static_cast<GLsizeiptr>(count * 4 * sizeof(float)), nullptr, GL_STREAM_READ);
    glGenTextures(1, &b.texture);
    glBindTexture(GL_TEXTURE_BUFFER, b.texture);
    glTexBuffer(GL_TEXTURE_BUFFER, GL_RGBA32F, image_buffer);
    glBindImageTexture(0, b.texture, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA32F);
    glUniform2i(glGetUniformLocation(program, "band_size"), width, height);
    glDispatchCompute(static_cast<GLuint>((width + kGroup - 1) / kGroup),
                      static_cast<GLuint>((height + kGroup - 1) / kGroup), 1);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT | GL_CLIENT_MAPPED_BUFFER_BARRIER_BIT);
    // The texture buffer's texels are the rect's pixels, row-major: the image's own layout.
    if (out) glGetBufferSubData(GL_TEXTURE_BUFFER, 0, static_cast<GLsizeiptr>(count * 4 * sizeof(float)), out->row(y0));
    std::vector<uint32_t> counts(count);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, count_buffer);
    glGetBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, static_cast<GLsizeiptr>(count * sizeof(uint32_t)), counts.data());
    check_gl("the GL ray caster's dispatch");
    for (uint32_t c : counts) {
      stats.samples += c >> 1;
      stats.rays_terminated += c & 1;
    }
    glBindImageTexture(0, 0, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA32F);
    glBindTexture(GL_TEXTURE_BUFFER, 0);
    glBindBuffer(GL_TEXTURE_BUFFER, 0);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
    return kept;
  }

  // Rows per dispatch: what the texture buffer and the storage blocks hold.
  int band_rows(const Rect& rect) const {
    const int64_t texels = std::min<int64_t>({context->max_texture_buffer_texels(),
                                              context->max_storage_block_bytes() / static_cast<int64_t>(sizeof(GpuRay)),
                                              int64_t{1} << 24});
    return static_cast<int>(std::clamp<int64_t>(texels / rect.width(), 1, rect.height()));
  }

  // Binds the program and textures for `body`, then unbinds them.
  void dispatching(const std::function<void()>& body) const {
    glUseProgram(program);
    set_uniforms();
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_3D, voxels);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_1D, classification);
    glActiveTexture(GL_TEXTURE2);
    glBindTexture(GL_TEXTURE_1D, specular_power);
    glActiveTexture(GL_TEXTURE0);
    body();
    glActiveTexture(GL_TEXTURE2);
    glBindTexture(GL_TEXTURE_1D, 0);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_1D, 0);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_3D, 0);
    glUseProgram(0);
  }
};

GlRayCaster::GlRayCaster(const volume::Volume& data, const Box3d& owned, const scene::TransferFunction& tf,
                         const scene::RenderSettings& settings)
    : impl_(std::make_unique<Impl>(data, owned, tf, settings)) {}

GlRayCaster::~GlRayCaster() = default;
GlRayCaster::GlRayCaster(GlRayCaster&&) noexcept = default;
GlRayCaster& GlRayCaster::operator=(GlRayCaster&&) noexcept = default;

std::string GlRayCaster::device() const { return impl_->context->description(); }
double GlRayCaster::step_world() const { return impl_->rays.step_world(); }

bool GlRayCaster::available(std::string* why) {
  try {
    GlContext::shared();
    return true;
  } catch (const Error& e) {
    if (why) *why = e.what();
    return false;
  }
}

PartialImage GlRayCaster::render(const scene::Camera& camera) const {
  Stopwatch clock;
  const Impl& m = *impl_;
  const volume::Grid& grid = m.data.grid();
  PartialImage out;
  const Rect rect = expected_rect(grid, m.owned, camera);
  out.image = image::Image(camera.width(), camera.height(), rect, image::Image::Uninitialised{});
  out.depth = camera.depth_range(Box3d{grid.world(m.owned.lo), grid.world(m.owned.hi)}).first;
  if (rect.empty()) return out;
  const RayTable table = m.rays.ray_table(camera, false);
  SCRIM_CHECK(table.rect == rect);

  GlContext::Scope scope(*m.context);
  m.resident.reset();
  const int band = m.band_rows(rect);
  m.dispatching([&] {
    for (int y = rect.y0; y < rect.y1; y += band) m.render_band(table, y, std::min(rect.y1, y + band), &out.image, out.stats);
  });
  out.stats.seconds = clock.seconds();
  return out;
}

GlRayCaster::Resident GlRayCaster::render_resident(const scene::Camera& camera) const {
  Stopwatch clock;
  const Impl& m = *impl_;
  const volume::Grid& grid = m.data.grid();
  Resident out;
  out.rect = expected_rect(grid, m.owned, camera);
  out.depth = camera.depth_range(Box3d{grid.world(m.owned.lo), grid.world(m.owned.hi)}).first;
  GlContext::Scope scope(*m.context);
  m.resident.reset();
  if (out.rect.empty()) return out;
  const RayTable table = m.rays.ray_table(camera, false);
  SCRIM_CHECK(table.rect == out.rect);
  if (m.band_rows(out.rect) < out.rect.height())
    throw Error(cat("the brick's image (", out.rect.width(), " x ", out.rect.height(), " pixels) is larger than this GL "
                    "device's texture buffer holds, so it cannot stay on the device in one piece; use a smaller image "
                    "or more ranks"));
  m.dispatching([&] { m.resident = m.render_band(table, out.rect.y0, out.rect.y1, nullptr, out.stats); });
  glFinish();  // CUDA (or the host) reads the buffer next: GL must have written it
  check_gl("the GL ray caster's resident render");
  out.buffer = m.resident->names[2];
  out.stats.seconds = clock.seconds();
  return out;
}

void GlRayCaster::with_context(const std::function<void()>& use) const {
  GlContext::Scope scope(*impl_->context);
  use();
}

void GlRayCaster::with_host_pixels(const Resident& resident, const std::function<void(const float*)>& use) const {
  GlContext::Scope scope(*impl_->context);
  if (resident.rect.empty()) return use(nullptr);
  SCRIM_CHECK(impl_->resident && impl_->resident->names[2] == resident.buffer);
  const GLsizeiptr bytes = static_cast<GLsizeiptr>(resident.rect.area() * 4 * static_cast<int64_t>(sizeof(float)));
  glBindBuffer(GL_TEXTURE_BUFFER, resident.buffer);
  const void* pixels = glMapBufferRange(GL_TEXTURE_BUFFER, 0, bytes, GL_MAP_READ_BIT);
  if (!pixels) {
    glBindBuffer(GL_TEXTURE_BUFFER, 0);
    throw Error("the GL ray caster's texture buffer could not be mapped into host memory (glMapBufferRange failed)");
  }
  struct Unmap {
    GLuint buffer;
    ~Unmap() {
      glBindBuffer(GL_TEXTURE_BUFFER, buffer);
      glUnmapBuffer(GL_TEXTURE_BUFFER);
      glBindBuffer(GL_TEXTURE_BUFFER, 0);
    }
  } unmap{resident.buffer};
  glBindBuffer(GL_TEXTURE_BUFFER, 0);
  use(static_cast<const float*>(pixels));
}

}  // namespace scrim::render
