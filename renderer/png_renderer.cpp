#include "png_renderer.h"

#include "tessellation.h"
#include "text_font.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>
#include <png.h>

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <unordered_map>

namespace prime::render {

namespace {

// Every GL entry point goes through OSMesaGetProcAddress: core-profile functions are not
// reliably exported as symbols, and a table per context keeps the renderer free of
// process-wide state.
#define PRIME_GL_FUNCTIONS(X)                                                                            \
  X(glGetString) X(glGetError) X(glGetIntegerv) X(glViewport) X(glClearColor) X(glClearDepth) X(glClear) \
  X(glEnable) X(glDisable) X(glBlendFuncSeparate) X(glDepthFunc) X(glDepthMask) X(glDrawElements)          \
  X(glReadPixels) X(glPixelStorei) X(glFinish) X(glGenFramebuffers) X(glDeleteFramebuffers)              \
  X(glBindFramebuffer) X(glFramebufferRenderbuffer) X(glCheckFramebufferStatus) X(glGenRenderbuffers)    \
  X(glDeleteRenderbuffers) X(glBindRenderbuffer) X(glRenderbufferStorageMultisample)                     \
  X(glRenderbufferStorage) X(glBlitFramebuffer) X(glReadBuffer) X(glCreateShader) X(glShaderSource)      \
  X(glCompileShader) X(glGetShaderiv) X(glGetShaderInfoLog) X(glDeleteShader) X(glCreateProgram)         \
  X(glAttachShader) X(glLinkProgram) X(glGetProgramiv) X(glGetProgramInfoLog) X(glDeleteProgram)         \
  X(glUseProgram) X(glGetUniformLocation) X(glUniform2f) X(glGenVertexArrays) X(glBindVertexArray)       \
  X(glDeleteVertexArrays) X(glGenBuffers) X(glBindBuffer) X(glBufferData) X(glBufferSubData) X(glDeleteBuffers)             \
  X(glVertexAttribPointer) X(glEnableVertexAttribArray) X(glGenTextures) X(glDeleteTextures) X(glBindTexture)  \
  X(glTexImage2D) X(glTexParameteri) X(glUniform1i) X(glActiveTexture)

struct GlFunctions {
#define PRIME_GL_MEMBER(name) decltype(&::name) name = nullptr;
  PRIME_GL_FUNCTIONS(PRIME_GL_MEMBER)
#undef PRIME_GL_MEMBER

  void load() {
#define PRIME_GL_LOAD(name)                                                                 \
  name = reinterpret_cast<decltype(&::name)>(OSMesaGetProcAddress(#name));                   \
  if (!name) throw std::runtime_error("OSMesa: OpenGL function " #name " is not available");
    PRIME_GL_FUNCTIONS(PRIME_GL_LOAD)
#undef PRIME_GL_LOAD
  }
};

constexpr const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec4 colour;
layout(location = 2) in vec2 texel;
uniform vec2 viewport;
out vec4 v_colour;
out vec2 v_texel;
void main() {
  gl_Position = vec4(2.0 * position.x / viewport.x - 1.0, 1.0 - 2.0 * position.y / viewport.y,
                     2.0 * position.z - 1.0, 1.0);
  v_colour = colour;
  v_texel = texel;
}
)";

constexpr const char* kSolidFragmentShader = R"(#version 330 core
in vec4 v_colour;
in vec2 v_texel;
out vec4 fragment;
void main() { fragment = v_colour; }
)";

// Text quads sit on whole pixels with one texel per pixel, so the pixel centre reads its
// own texel: FreeType's anti-aliased coverage arrives unfiltered. A program of its own:
// llvmpipe runs both sides of a per-fragment branch, so one shader for both would make
// every map polygon pay for a texture fetch.
constexpr const char* kTextFragmentShader = R"(#version 330 core
in vec4 v_colour;
in vec2 v_texel;
uniform sampler2D atlas;
out vec4 fragment;
void main() {
  float coverage = texelFetch(atlas, ivec2(v_texel), 0).r;
  if (coverage <= 0.0) discard;
  fragment = vec4(v_colour.rgb, v_colour.a * coverage);
}
)";

// Labels' coverage bitmaps packed in rows (shelves) into one single-channel texture per
// frame; each label is one quad, so its glyphs blend once like any other primitive.
class TextAtlas {
 public:
  static constexpr int kWidth = 2048;

  void clear() {
    pixels_.clear();
    height_ = shelf_y_ = shelf_h_ = cursor_x_ = 0;
    width_ = kWidth;
  }
  // Top-left texel of a free w x h region.
  std::pair<int, int> place(const TextBitmap& bitmap) {
    const int w = bitmap.width, h = bitmap.height;
    if (w > width_) grow_width(w);
    if (cursor_x_ + w > width_) {
      shelf_y_ += shelf_h_;
      shelf_h_ = cursor_x_ = 0;
    }
    const int x = cursor_x_, y = shelf_y_;
    cursor_x_ += w;
    shelf_h_ = std::max(shelf_h_, h);
    if (y + h > height_) {
      height_ = y + h;
      pixels_.resize(static_cast<std::size_t>(width_) * height_, 0);
    }
    for (int row = 0; row < h; ++row)
      std::memcpy(pixels_.data() + static_cast<std::size_t>(y + row) * width_ + x,
                  bitmap.coverage.data() + static_cast<std::size_t>(row) * w, static_cast<std::size_t>(w));
    return {x, y};
  }
  int width() const { return width_; }
  int height() const { return height_; }
  const std::uint8_t* data() const { return pixels_.data(); }

 private:
  void grow_width(int w) {
    std::vector<std::uint8_t> wider(static_cast<std::size_t>(w) * height_, 0);
    for (int row = 0; row < height_; ++row)
      std::memcpy(wider.data() + static_cast<std::size_t>(row) * w, pixels_.data() + static_cast<std::size_t>(row) * width_,
                  static_cast<std::size_t>(width_));
    pixels_ = std::move(wider);
    width_ = w;
  }
  std::vector<std::uint8_t> pixels_;
  int width_ = kWidth, height_ = 0, shelf_y_ = 0, shelf_h_ = 0, cursor_x_ = 0;
};

// Rasterised labels by text, size and sub-pixel offset (to an eighth of a pixel): figures
// redrawn by a worker repeat most of their labels.
class TextBitmapCache {
 public:
  const TextBitmap& get(const std::string& text, double size_px, double frac_x, double frac_y) {
    const int qx = static_cast<int>(std::lround(frac_x * 8.0)) % 8, qy = static_cast<int>(std::lround(frac_y * 8.0)) % 8;
    std::string key = text;
    key += '\0';
    key += std::to_string(std::lround(size_px * 64.0));
    key += ',';
    key += std::to_string(qx);
    key += ',';
    key += std::to_string(qy);
    if (auto it = bitmaps_.find(key); it != bitmaps_.end()) return it->second;
    if (bitmaps_.size() >= kMaxEntries) bitmaps_.clear();
    return bitmaps_.emplace(std::move(key), FigureFont::instance().rasterize(text, size_px, qx / 8.0, qy / 8.0))
        .first->second;
  }

 private:
  static constexpr std::size_t kMaxEntries = 4096;
  std::unordered_map<std::string, TextBitmap> bitmaps_;
};

std::vector<PixelPoint> to_pixels(const std::vector<WorldPoint>& points, const View& view) {
  std::vector<PixelPoint> out;
  out.reserve(points.size());
  for (const auto& p : points) out.push_back(view.to_pixel(p));
  return out;
}

// Each primitive owns two depth slots: its fill, then its stroke just above it.
struct MeshBuilder {
  TriangleMesh& mesh;
  const View& view;
  TextAtlas& atlas;
  TextBitmapCache& text_cache;
  float fill_depth = 0.5f, stroke_depth = 0.5f;

  void stroke(const std::vector<PixelPoint>& pts, const Stroke& s, bool closed, float depth) const {
    mesh.begin_primitive(with_opacity(s.color, s.opacity), depth);
    stroke_dashed(mesh, pts, stroke_width_px(s, view), dash_px(s, view), s.join, s.cap, closed);
  }
  void operator()(const PolylineShape& p) const { stroke(to_pixels(p.points, view), p.stroke, false, stroke_depth); }
  void operator()(const PolygonShape& p) const {
    const auto pts = to_pixels(p.points, view);
    if (p.fill) {
      mesh.begin_primitive(with_opacity(*p.fill, p.fill_opacity), fill_depth);
      fill_polygon(mesh, pts);
    }
    if (p.stroke) stroke(pts, *p.stroke, true, stroke_depth);
  }
  void operator()(const Marker& m) const {
    mesh.begin_primitive(with_opacity(m.fill, m.opacity), fill_depth);
    const auto outline = marker_outline_px(m, view);
    if (m.shape == MarkerShape::Circle)
      fill_circle(mesh, view.to_pixel(m.at), 0.5 * m.size_px);
    else
      fill_polygon(mesh, outline);
    if (!m.outline) return;
    if (m.shape == MarkerShape::Circle) {
      const PixelPoint c = view.to_pixel(m.at);
      const double r = 0.5 * m.size_px;
      std::vector<PixelPoint> ring;
      const int steps = std::clamp(static_cast<int>(r * 2.0), 12, 64);
      for (int i = 0; i < steps; ++i) {
        const double a = 2.0 * 3.14159265358979323846 * i / steps;
        ring.push_back({c.x + r * std::cos(a), c.y + r * std::sin(a)});
      }
      stroke(ring, *m.outline, true, stroke_depth);
    } else {
      stroke(outline, *m.outline, true, stroke_depth);
    }
  }
  void operator()(const Arrow& a) const {
    // One depth for shaft and head: where they overlap a translucent arrow blends once.
    const ArrowPixels g = arrow_pixels(a, view);
    stroke({g.shaft_from, g.shaft_to}, a.stroke, false, stroke_depth);
    fill_polygon(mesh, {g.head[0], g.head[1], g.head[2]});
    stroke_polyline(mesh, {g.head[0], g.head[1], g.head[2]}, stroke_width_px(a.stroke, view), a.stroke.join,
                    LineCap::Butt, true);
  }
  void operator()(const TextLabel& t) const {
    if (t.text.empty()) return;
    PixelPoint origin = view.to_pixel(t.at);
    origin.x += text_anchor_offset_px(t);
    // Far off the image: nothing to rasterise (and no unbounded bitmap).
    if (!(origin.x > -1e5 && origin.x < 1e5 && origin.y > -1e5 && origin.y < 1e5)) return;
    if (text_width_px(t.text, t.size_px) > 4.0 * kMaxFigureSidePx || t.size_px > kMaxFigureSidePx) return;
    const double ox = std::floor(origin.x), oy = std::floor(origin.y);
    const TextBitmap& bitmap = text_cache.get(t.text, t.size_px, origin.x - ox, origin.y - oy);
    if (bitmap.width <= 0 || bitmap.height <= 0) return;
    const auto [u0, v0] = atlas.place(bitmap);
    const double x0 = ox - bitmap.origin_x, y0 = oy - bitmap.origin_y;
    const double x1 = x0 + bitmap.width, y1 = y0 + bitmap.height;
    const float tu0 = static_cast<float>(u0), tv0 = static_cast<float>(v0);
    const float tu1 = tu0 + static_cast<float>(bitmap.width), tv1 = tv0 + static_cast<float>(bitmap.height);
    mesh.begin_primitive(t.color, stroke_depth);
    const std::uint32_t a = mesh.textured_vertex({x0, y0}, tu0, tv0), b = mesh.textured_vertex({x1, y0}, tu1, tv0);
    const std::uint32_t c = mesh.textured_vertex({x1, y1}, tu1, tv1), d = mesh.textured_vertex({x0, y1}, tu0, tv1);
    mesh.triangle(a, b, c);
    mesh.triangle(a, c, d);
  }
};

struct PngWriteTarget {
  std::vector<std::uint8_t>* out;
  char error[256];
};

void png_append(png_structp png, png_bytep data, png_size_t length) {
  auto* target = static_cast<PngWriteTarget*>(png_get_io_ptr(png));
  target->out->insert(target->out->end(), data, data + length);
}

void png_flush_nothing(png_structp) {}

void png_fail(png_structp png, png_const_charp message) {
  auto* target = static_cast<PngWriteTarget*>(png_get_error_ptr(png));
  std::snprintf(target->error, sizeof target->error, "%s", message);
  png_longjmp(png, 1);
}

void png_warn(png_structp, png_const_charp) {}

// Plain C control flow only between setjmp and the end: no objects with destructors are
// created here, so a longjmp from libpng skips nothing.
bool encode_png_rows(PngWriteTarget* target, png_bytep* rows, int width, int height, int level) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, target, png_fail, png_warn);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, target, png_append, png_flush_nothing);
  png_set_compression_level(png, level);
  // Filters cost as much as deflate at low levels; "up" alone keeps most of the gain on
  // figures (flat areas, long horizontal runs).
  png_set_filter(png, PNG_FILTER_TYPE_BASE, level == 0 ? PNG_FILTER_NONE : PNG_FILTER_UP);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8, PNG_COLOR_TYPE_RGBA,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_BASE, PNG_FILTER_TYPE_BASE);
  png_set_rows(png, info, rows);
  png_write_png(png, info, PNG_TRANSFORM_IDENTITY, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

void check_grid(const std::vector<Figure>& tiles, int columns) {
  if (tiles.empty()) throw std::invalid_argument("invalid figure grid: no tiles");
  if (columns <= 0) throw std::invalid_argument("invalid figure grid: columns must be positive");
  for (std::size_t i = 1; i < tiles.size(); ++i)
    if (tiles[i].view.width_px != tiles[0].view.width_px || tiles[i].view.height_px != tiles[0].view.height_px)
      throw std::invalid_argument("invalid figure grid: tile " + std::to_string(i) + " differs in size from tile 0");
  const std::size_t rows = (tiles.size() + static_cast<std::size_t>(columns) - 1) / static_cast<std::size_t>(columns);
  const long width = static_cast<long>(tiles[0].view.width_px) * columns;
  const long height = static_cast<long>(tiles[0].view.height_px) * static_cast<long>(rows);
  if (width > kMaxFigureSidePx || height > kMaxFigureSidePx)
    throw std::invalid_argument("invalid figure grid: " + std::to_string(width) + "x" + std::to_string(height) +
                                " exceeds " + std::to_string(kMaxFigureSidePx) + " px on a side");
}

}  // namespace

std::vector<std::uint8_t> encode_png(const std::uint8_t* rgba, int width, int height, int level) {
  if (width <= 0 || height <= 0 || width > 65535 || height > 65535)
    throw std::invalid_argument("encode_png: size " + std::to_string(width) + "x" + std::to_string(height) +
                                " is outside 1..65535");
  if (level < 0 || level > 9) throw std::invalid_argument("encode_png: level " + std::to_string(level) + " is outside 0..9");
  std::vector<std::uint8_t> out;
  out.reserve(static_cast<std::size_t>(width) * height / 2);
  std::vector<png_bytep> rows(static_cast<std::size_t>(height));
  for (int y = 0; y < height; ++y)
    rows[static_cast<std::size_t>(y)] = const_cast<png_bytep>(rgba + static_cast<std::size_t>(y) * width * 4);
  PngWriteTarget target{&out, {}};
  if (!encode_png_rows(&target, rows.data(), width, height, level))
    throw std::runtime_error(std::string("libpng failed to encode: ") + (target.error[0] ? target.error : "out of memory"));
  return out;
}

std::vector<std::uint8_t> encode_png(const RgbaImage& image, int level) {
  if (image.pixels.size() != static_cast<std::size_t>(image.width) * image.height * 4)
    throw std::invalid_argument("encode_png: pixel buffer does not match the image size");
  return encode_png(image.pixels.data(), image.width, image.height, level);
}

struct PngRenderer::Impl {
  OSMesaContext context = nullptr;
  std::uint8_t default_buffer[4] = {};  // OSMesaMakeCurrent wants one; drawing goes to FBOs
  GlFunctions gl;
  bool core = false;
  int samples = 4;
  std::string description;
  GLuint program = 0, text_program = 0, vertex_array = 0, vertex_buffer = 0, index_buffer = 0;
  GLint viewport_uniform = -1, text_viewport_uniform = -1, atlas_uniform = -1;
  // Index ranges of the mesh in drawing order, each drawn with the solid or the text
  // program: switching per run keeps the primitives' order exact.
  struct DrawRun {
    std::size_t first = 0, count = 0;
    bool text = false;
  };
  std::vector<DrawRun> runs;
  GLuint atlas_texture = 0;
  TextAtlas atlas;
  TextBitmapCache text_cache;
  GLuint msaa_fbo = 0, msaa_colour = 0, msaa_depth = 0, resolve_fbo = 0, resolve_colour = 0;
  int fb_width = 0, fb_height = 0;
  TriangleMesh mesh;
  std::size_t vertex_capacity = 0, index_capacity = 0;  // bytes allocated in the buffers
  std::size_t triangles = 0;

  explicit Impl(int requested_samples) {
    const int core_attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_STENCIL_BITS, 0,
                                OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 4,
                                OSMESA_CONTEXT_MINOR_VERSION, 5, 0};
    context = OSMesaCreateContextAttribs(core_attribs, nullptr);
    core = context != nullptr;
    if (!context) {
      const int compat_attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_STENCIL_BITS, 0,
                                    OSMESA_PROFILE, OSMESA_COMPAT_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 3,
                                    OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
      context = OSMesaCreateContextAttribs(compat_attribs, nullptr);
    }
    if (!context) throw std::runtime_error("OSMesa: could not create an OpenGL 3.3+ context");
    try {
      make_current();
      gl.load();
      build_program();
      GLint max_samples = 1;
      gl.glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
      samples = std::clamp(requested_samples, 1, std::max(1, static_cast<int>(max_samples)));
      description = std::string("OpenGL ") + reinterpret_cast<const char*>(gl.glGetString(GL_VERSION)) +
                    (core ? " core" : " compatibility") + ", " +
                    reinterpret_cast<const char*>(gl.glGetString(GL_RENDERER)) + ", " + std::to_string(samples) +
                    "x MSAA";
    } catch (...) {
      release();
      throw;
    }
  }

  ~Impl() { release(); }

  void make_current() {
    if (!OSMesaMakeCurrent(context, default_buffer, GL_UNSIGNED_BYTE, 1, 1))
      throw std::runtime_error("OSMesa: could not make the context current");
  }

  void release() {
    if (!context) return;
    if (OSMesaMakeCurrent(context, default_buffer, GL_UNSIGNED_BYTE, 1, 1) && gl.glDeleteProgram) {
      delete_framebuffers();
      if (vertex_buffer) gl.glDeleteBuffers(1, &vertex_buffer);
      if (index_buffer) gl.glDeleteBuffers(1, &index_buffer);
      if (vertex_array) gl.glDeleteVertexArrays(1, &vertex_array);
      if (program) gl.glDeleteProgram(program);
      if (text_program) gl.glDeleteProgram(text_program);
      if (atlas_texture) gl.glDeleteTextures(1, &atlas_texture);
      gl.glFinish();
    }
    OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
    OSMesaDestroyContext(context);
    context = nullptr;
  }

  GLuint compile(GLenum type, const char* source) {
    const GLuint shader = gl.glCreateShader(type);
    gl.glShaderSource(shader, 1, &source, nullptr);
    gl.glCompileShader(shader);
    GLint ok = 0;
    gl.glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[1024] = {};
      gl.glGetShaderInfoLog(shader, sizeof log, nullptr, log);
      gl.glDeleteShader(shader);
      throw std::runtime_error(std::string("OSMesa: shader does not compile: ") + log);
    }
    return shader;
  }

  GLuint link(const char* fragment_source) {
    const GLuint vs = compile(GL_VERTEX_SHADER, kVertexShader);
    const GLuint fs = compile(GL_FRAGMENT_SHADER, fragment_source);
    const GLuint linked = gl.glCreateProgram();
    gl.glAttachShader(linked, vs);
    gl.glAttachShader(linked, fs);
    gl.glLinkProgram(linked);
    gl.glDeleteShader(vs);
    gl.glDeleteShader(fs);
    GLint ok = 0;
    gl.glGetProgramiv(linked, GL_LINK_STATUS, &ok);
    if (!ok) {
      char log[1024] = {};
      gl.glGetProgramInfoLog(linked, sizeof log, nullptr, log);
      gl.glDeleteProgram(linked);
      throw std::runtime_error(std::string("OSMesa: shader program does not link: ") + log);
    }
    return linked;
  }

  void build_program() {
    program = link(kSolidFragmentShader);
    text_program = link(kTextFragmentShader);
    viewport_uniform = gl.glGetUniformLocation(program, "viewport");
    text_viewport_uniform = gl.glGetUniformLocation(text_program, "viewport");
    atlas_uniform = gl.glGetUniformLocation(text_program, "atlas");
    gl.glGenTextures(1, &atlas_texture);
    gl.glBindTexture(GL_TEXTURE_2D, atlas_texture);
    gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    gl.glGenVertexArrays(1, &vertex_array);
    gl.glBindVertexArray(vertex_array);
    gl.glGenBuffers(1, &vertex_buffer);
    gl.glBindBuffer(GL_ARRAY_BUFFER, vertex_buffer);
    gl.glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(GlVertex), reinterpret_cast<void*>(offsetof(GlVertex, x)));
    gl.glVertexAttribPointer(1, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(GlVertex),
                             reinterpret_cast<void*>(offsetof(GlVertex, rgba)));
    gl.glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, sizeof(GlVertex), reinterpret_cast<void*>(offsetof(GlVertex, u)));
    gl.glEnableVertexAttribArray(0);
    gl.glEnableVertexAttribArray(1);
    gl.glEnableVertexAttribArray(2);
    gl.glGenBuffers(1, &index_buffer);
    gl.glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, index_buffer);  // recorded in the vertex array
  }

  void delete_framebuffers() {
    if (msaa_fbo) gl.glDeleteFramebuffers(1, &msaa_fbo);
    if (resolve_fbo) gl.glDeleteFramebuffers(1, &resolve_fbo);
    const GLuint renderbuffers[] = {msaa_colour, msaa_depth, resolve_colour};
    for (GLuint rb : renderbuffers)
      if (rb) gl.glDeleteRenderbuffers(1, &rb);
    msaa_fbo = msaa_colour = msaa_depth = resolve_fbo = resolve_colour = 0;
    fb_width = fb_height = 0;
  }

  void ensure_framebuffers(int width, int height) {
    if (width == fb_width && height == fb_height) return;
    delete_framebuffers();
    gl.glGenRenderbuffers(1, &msaa_colour);
    gl.glBindRenderbuffer(GL_RENDERBUFFER, msaa_colour);
    gl.glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, width, height);
    gl.glGenRenderbuffers(1, &msaa_depth);
    gl.glBindRenderbuffer(GL_RENDERBUFFER, msaa_depth);
    gl.glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, width, height);
    gl.glGenFramebuffers(1, &msaa_fbo);
    gl.glBindFramebuffer(GL_FRAMEBUFFER, msaa_fbo);
    gl.glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, msaa_colour);
    gl.glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, msaa_depth);
    if (gl.glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("OSMesa: multisampled framebuffer is incomplete");
    gl.glGenRenderbuffers(1, &resolve_colour);
    gl.glBindRenderbuffer(GL_RENDERBUFFER, resolve_colour);
    gl.glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
    gl.glGenFramebuffers(1, &resolve_fbo);
    gl.glBindFramebuffer(GL_FRAMEBUFFER, resolve_fbo);
    gl.glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, resolve_colour);
    if (gl.glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("OSMesa: resolve framebuffer is incomplete");
    fb_width = width;
    fb_height = height;
  }

  void build_mesh(const Figure& figure, const std::vector<Layer>& overlays) {
    mesh.clear();
    atlas.clear();
    const std::size_t count = figure.primitive_count() + [&] {
      std::size_t n = 0;
      for (const auto& l : overlays) n += l.primitives.size();
      return n;
    }();
    const double slots = 2.0 * static_cast<double>(count) + 2.0;
    std::size_t index = 0;
    MeshBuilder builder{mesh, figure.view, atlas, text_cache};
    runs.clear();
    const auto add_layer = [&](const Layer& layer) {
      for (const auto& p : layer.primitives) {
        builder.fill_depth = static_cast<float>(1.0 - (2.0 * static_cast<double>(index) + 1.0) / slots);
        builder.stroke_depth = static_cast<float>(1.0 - (2.0 * static_cast<double>(index) + 2.0) / slots);
        const std::size_t before = mesh.indices().size();
        std::visit(builder, p);
        ++index;
        const std::size_t added = mesh.indices().size() - before;
        if (added == 0) continue;
        const bool text = std::holds_alternative<TextLabel>(p);
        if (!runs.empty() && runs.back().text == text)
          runs.back().count += added;
        else
          runs.push_back({before, added, text});
      }
    };
    for (const auto& layer : figure.layers) add_layer(layer);
    for (const auto& layer : overlays) add_layer(layer);
  }

  RgbaImage render(const Figure& figure) {
    validate(figure);
    const std::vector<Layer> overlays = overlay_layers(figure);
    build_mesh(figure, overlays);
    const int width = figure.view.width_px, height = figure.view.height_px;
    make_current();
    ensure_framebuffers(width, height);

    gl.glBindFramebuffer(GL_FRAMEBUFFER, msaa_fbo);
    gl.glViewport(0, 0, width, height);
    const Rgba bg = figure.background;
    gl.glClearColor(bg.r / 255.0f, bg.g / 255.0f, bg.b / 255.0f, bg.a / 255.0f);
    gl.glClearDepth(1.0);
    gl.glDepthMask(GL_TRUE);
    gl.glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    gl.glEnable(GL_DEPTH_TEST);
    gl.glDepthFunc(GL_LESS);
    gl.glEnable(GL_BLEND);
    gl.glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    gl.glEnable(GL_MULTISAMPLE);

    gl.glUseProgram(text_program);
    gl.glUniform2f(text_viewport_uniform, static_cast<float>(width), static_cast<float>(height));
    gl.glUniform1i(atlas_uniform, 0);
    gl.glUseProgram(program);
    gl.glUniform2f(viewport_uniform, static_cast<float>(width), static_cast<float>(height));
    gl.glActiveTexture(GL_TEXTURE0);
    gl.glBindTexture(GL_TEXTURE_2D, atlas_texture);
    if (atlas.height() > 0) {
      gl.glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
      gl.glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, atlas.width(), atlas.height(), 0, GL_RED, GL_UNSIGNED_BYTE, atlas.data());
    }
    gl.glBindVertexArray(vertex_array);
    upload(GL_ARRAY_BUFFER, vertex_buffer, vertex_capacity, mesh.vertices().data(),
           mesh.vertices().size() * sizeof(GlVertex));
    upload(GL_ELEMENT_ARRAY_BUFFER, index_buffer, index_capacity, mesh.indices().data(),
           mesh.indices().size() * sizeof(std::uint32_t));
    for (const DrawRun& run : runs) {
      gl.glUseProgram(run.text ? text_program : program);
      gl.glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(run.count), GL_UNSIGNED_INT,
                        reinterpret_cast<const void*>(run.first * sizeof(std::uint32_t)));
    }
    triangles = mesh.triangle_count();

    gl.glBindFramebuffer(GL_READ_FRAMEBUFFER, msaa_fbo);
    gl.glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_fbo);
    gl.glBlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    gl.glBindFramebuffer(GL_READ_FRAMEBUFFER, resolve_fbo);
    gl.glPixelStorei(GL_PACK_ALIGNMENT, 1);
    RgbaImage image;
    image.width = width;
    image.height = height;
    image.pixels.resize(static_cast<std::size_t>(width) * height * 4);
    gl.glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, image.pixels.data());
    gl.glBindFramebuffer(GL_FRAMEBUFFER, 0);
    if (const GLenum error = gl.glGetError(); error != GL_NO_ERROR)
      throw std::runtime_error("OpenGL error " + std::to_string(error) + " while rendering a figure");
    flip_rows(image);
    return image;
  }


  // Grow-only storage: re-specifying a buffer every frame churns llvmpipe's allocator.
  void upload(GLenum target, GLuint buffer, std::size_t& capacity, const void* data, std::size_t bytes) {
    gl.glBindBuffer(target, buffer);
    if (bytes > capacity) {
      capacity = std::max(bytes, capacity * 3 / 2);
      gl.glBufferData(target, static_cast<GLsizeiptr>(capacity), nullptr, GL_STREAM_DRAW);
    }
    if (bytes > 0) gl.glBufferSubData(target, 0, static_cast<GLsizeiptr>(bytes), data);
  }

  // GL's rows run bottom-up; images here run top-down.
  static void flip_rows(RgbaImage& image) {
    const std::size_t row = static_cast<std::size_t>(image.width) * 4;
    std::vector<std::uint8_t> tmp(row);
    for (int y = 0; y < image.height / 2; ++y) {
      std::uint8_t* a = image.pixels.data() + static_cast<std::size_t>(y) * row;
      std::uint8_t* b = image.pixels.data() + static_cast<std::size_t>(image.height - 1 - y) * row;
      std::memcpy(tmp.data(), a, row);
      std::memcpy(a, b, row);
      std::memcpy(b, tmp.data(), row);
    }
  }
};

PngRenderer::PngRenderer(int samples) : impl_(std::make_unique<Impl>(samples)) {}
PngRenderer::~PngRenderer() = default;

RgbaImage PngRenderer::render_rgba(const Figure& figure) { return impl_->render(figure); }

std::vector<std::uint8_t> PngRenderer::render_png(const Figure& figure, int level) {
  return encode_png(render_rgba(figure), level);
}

RgbaImage PngRenderer::render_grid_rgba(const std::vector<Figure>& tiles, int columns) {
  check_grid(tiles, columns);
  for (const auto& t : tiles) validate(t);
  const int tile_w = tiles[0].view.width_px, tile_h = tiles[0].view.height_px;
  const int rows = static_cast<int>((tiles.size() + static_cast<std::size_t>(columns) - 1) / static_cast<std::size_t>(columns));
  RgbaImage grid;
  grid.width = tile_w * columns;
  grid.height = tile_h * rows;
  grid.pixels.resize(static_cast<std::size_t>(grid.width) * grid.height * 4);
  const Rgba bg = tiles[0].background;
  for (std::size_t i = 0; i < grid.pixels.size(); i += 4) {
    grid.pixels[i] = bg.r;
    grid.pixels[i + 1] = bg.g;
    grid.pixels[i + 2] = bg.b;
    grid.pixels[i + 3] = bg.a;
  }
  for (std::size_t t = 0; t < tiles.size(); ++t) {
    const RgbaImage tile = render_rgba(tiles[t]);
    const int x0 = static_cast<int>(t) % columns * tile_w, y0 = static_cast<int>(t) / columns * tile_h;
    for (int y = 0; y < tile_h; ++y)
      std::memcpy(grid.pixels.data() + (static_cast<std::size_t>(y0 + y) * grid.width + x0) * 4,
                  tile.pixels.data() + static_cast<std::size_t>(y) * tile_w * 4, static_cast<std::size_t>(tile_w) * 4);
  }
  return grid;
}

std::vector<std::uint8_t> PngRenderer::render_grid_png(const std::vector<Figure>& tiles, int columns, int level) {
  return encode_png(render_grid_rgba(tiles, columns), level);
}

std::string PngRenderer::description() const { return impl_->description; }
std::size_t PngRenderer::last_triangle_count() const { return impl_->triangles; }

}  // namespace prime::render
