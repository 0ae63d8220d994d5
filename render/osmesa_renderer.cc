#include "render/osmesa_renderer.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <cstring>
#include <vector>

#include "env/core/error.h"
#include "render/frame_mesh.h"

namespace imapsim {

struct OsmesaRenderer::Impl {
  RenderOptions options;
  OSMesaContext context = nullptr;
  std::vector<std::uint8_t> buffer;  // OSMesa's colour buffer (RGBA, bottom row first)
  GLuint msaa_fbo = 0, msaa_rb = 0;
  int samples = 1;
  FrameMesh mesh;

  void make_current() {
    if (!OSMesaMakeCurrent(context, buffer.data(), GL_UNSIGNED_BYTE, options.width, options.height))
      IMAPSIM_FAIL("OSMesa: cannot make the ", options.width, "x", options.height, " context current");
  }
};

OsmesaRenderer::OsmesaRenderer(RenderOptions options) : impl_(std::make_unique<Impl>()) {
  validate(options);
  Impl& m = *impl_;
  m.options = options;
  // Compatibility profile: fixed-function client arrays are all this renderer needs.
  const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_STENCIL_BITS, 0,
                         OSMESA_ACCUM_BITS, 0, OSMESA_PROFILE, OSMESA_COMPAT_PROFILE, 0};
  m.context = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!m.context) IMAPSIM_FAIL("OSMesa: cannot create an off-screen GL context (is libosmesa6 installed?)");
  m.buffer.assign(static_cast<std::size_t>(options.width) * options.height * 4, 0);
  m.make_current();

  GLint max_samples = 0;
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  const int want = options.msaa_samples <= 1 ? 1 : std::min(options.msaa_samples, static_cast<int>(max_samples));
  if (want > 1) {
    glGenFramebuffers(1, &m.msaa_fbo);
    glGenRenderbuffers(1, &m.msaa_rb);
    glBindRenderbuffer(GL_RENDERBUFFER, m.msaa_rb);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, want, GL_RGBA8, options.width, options.height);
    glBindFramebuffer(GL_FRAMEBUFFER, m.msaa_fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, m.msaa_rb);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE) {
      GLint got = 0;
      glGetRenderbufferParameteriv(GL_RENDERBUFFER, GL_RENDERBUFFER_SAMPLES, &got);
      m.samples = std::max(1, static_cast<int>(got));
    } else {  // no usable MSAA: draw straight into the OSMesa buffer, aliased
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
      glDeleteRenderbuffers(1, &m.msaa_rb);
      glDeleteFramebuffers(1, &m.msaa_fbo);
      m.msaa_fbo = m.msaa_rb = 0;
    }
  }
}

OsmesaRenderer::~OsmesaRenderer() {
  if (!impl_ || !impl_->context) return;
  Impl& m = *impl_;
  if (OSMesaMakeCurrent(m.context, m.buffer.data(), GL_UNSIGNED_BYTE, m.options.width, m.options.height)) {
    if (m.msaa_rb) glDeleteRenderbuffers(1, &m.msaa_rb);
    if (m.msaa_fbo) glDeleteFramebuffers(1, &m.msaa_fbo);
  }
  OSMesaDestroyContext(m.context);
}

int OsmesaRenderer::width() const { return impl_->options.width; }
int OsmesaRenderer::height() const { return impl_->options.height; }
const RenderOptions& OsmesaRenderer::options() const { return impl_->options; }
int OsmesaRenderer::msaa_samples() const { return impl_->samples; }

RgbImage OsmesaRenderer::render(const SceneDrawing& scene) {
  Impl& m = *impl_;
  const RenderOptions& o = m.options;
  build_frame_mesh(scene, o, m.mesh);
  m.make_current();

  glBindFramebuffer(GL_FRAMEBUFFER, m.msaa_fbo);
  glViewport(0, 0, o.width, o.height);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glOrtho(0.0, o.width, o.height, 0.0, -1.0, 1.0);  // pixel space, y down
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glClearColor(o.background.r / 255.0f, o.background.g / 255.0f, o.background.b / 255.0f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  // Destination alpha stays 1 so the read-back pixels are opaque.
  glEnable(GL_BLEND);
  glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ZERO, GL_ONE);
  if (m.mesh.vertex_count() > 0) {
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_COLOR_ARRAY);
    glVertexPointer(2, GL_FLOAT, 0, m.mesh.xy.data());
    glColorPointer(4, GL_UNSIGNED_BYTE, 0, m.mesh.rgba.data());
    glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(m.mesh.vertex_count()));
    glDisableClientState(GL_COLOR_ARRAY);
    glDisableClientState(GL_VERTEX_ARRAY);
  }
  if (m.msaa_fbo) {  // resolve the samples into OSMesa's buffer
    glBindFramebuffer(GL_READ_FRAMEBUFFER, m.msaa_fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    glBlitFramebuffer(0, 0, o.width, o.height, 0, 0, o.width, o.height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  }
  glFinish();
  if (const GLenum err = glGetError(); err != GL_NO_ERROR)
    IMAPSIM_FAIL("OSMesa: GL error 0x", std::hex, err, " while rendering a ", std::dec, o.width, "x", o.height, " frame");

  // OSMesa's buffer holds RGBA with the bottom row first: drop alpha and flip.
  RgbImage img;
  img.width = o.width;
  img.height = o.height;
  img.rgb.resize(static_cast<std::size_t>(o.width) * o.height * 3);
  for (int row = 0; row < o.height; ++row) {
    const std::uint8_t* src = m.buffer.data() + static_cast<std::size_t>(o.height - 1 - row) * o.width * 4;
    std::uint8_t* dst = img.rgb.data() + static_cast<std::size_t>(row) * o.width * 3;
    for (int col = 0; col < o.width; ++col) {
      dst[3 * col] = src[4 * col];
      dst[3 * col + 1] = src[4 * col + 1];
      dst[3 * col + 2] = src[4 * col + 2];
    }
  }
  return img;
}

}  // namespace imapsim
