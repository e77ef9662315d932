#include "sim/rgb_renderer.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>

#include <algorithm>
#include <cmath>

#include "core/check.h"

namespace kinsim::sim {
namespace {

constexpr double kNear = 0.05, kFar = 30.0;  // m

/// RAII OSMesa context with its colour buffer.
class GlContext {
 public:
  GlContext() {
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 0,
                           OSMESA_PROFILE, OSMESA_COMPAT_PROFILE, 0};
    ctx_ = OSMesaCreateContextAttribs(attribs, nullptr);
    if (ctx_ == nullptr) ctx_ = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
    if (ctx_ == nullptr) throw RuntimeError("OSMesa: cannot create an offscreen GL context");
    MakeCurrent(1, 1);
  }
  ~GlContext() { OSMesaDestroyContext(ctx_); }
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  void MakeCurrent(int width, int height) {
    const size_t n = static_cast<size_t>(width) * height * 4;
    if (buffer_.size() != n) buffer_.assign(n, 0);
    if (!OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, width, height))
      throw RuntimeError("OSMesa: cannot make the context current");
  }
  const uint8_t* buffer() const { return buffer_.data(); }

 private:
  OSMesaContext ctx_ = nullptr;
  std::vector<uint8_t> buffer_;
};

struct GpuPart {
  GLuint vbo_pos = 0, vbo_nrm = 0, vbo_col = 0, vbo_uv = 0, ibo = 0, texture = 0;
  GLuint vbo_label = 0;  // per-vertex label colours (label low, high byte, skin 255/0), when skin varies
  GLsizei index_count = 0;
  Eigen::Vector3f color;  // used when the part has no vertex colours
};

}  // namespace

struct RgbRenderer::Impl {
  const Scenario& scenario;
  GlContext gl;
  std::vector<std::vector<GpuPart>> parts;  // per object
  std::vector<uint8_t> readback;
  std::vector<float> depth_readback;

  explicit Impl(const Scenario& s) : scenario(s) { Upload(); }

  ~Impl() {
    try {
      gl.MakeCurrent(1, 1);
    } catch (...) {
      return;  // the context is gone with the process; nothing to release into
    }
    for (auto& object : parts)
      for (auto& p : object) {
        GLuint buffers[] = {p.vbo_pos, p.vbo_nrm, p.vbo_col, p.vbo_uv, p.ibo, p.vbo_label};
        glDeleteBuffers(6, buffers);
        if (p.texture) glDeleteTextures(1, &p.texture);
      }
  }

  template <typename T>
  static GLuint Buffer(GLenum target, const std::vector<T>& data) {
    if (data.empty()) return 0;
    GLuint id = 0;
    glGenBuffers(1, &id);
    glBindBuffer(target, id);
    glBufferData(target, data.size() * sizeof(T), data.data(), GL_STATIC_DRAW);
    return id;
  }

  void Upload() {
    for (size_t oi = 0; oi < scenario.objects.size(); ++oi) {
      const ObjectSpec& o = scenario.objects[oi];
      std::vector<GpuPart> gpu;
      for (size_t pi = 0; pi < o.mesh->parts.size(); ++pi) {
        const MeshPart& part = o.mesh->parts[pi];
        GpuPart g;
        if (pi < o.skin_vertices.size() && !o.skin_vertices[pi].empty()) {
          const unsigned label = static_cast<unsigned>(oi + 1);
          std::vector<uint8_t> colours;
          colours.reserve(o.skin_vertices[pi].size() * 3);
          for (const uint8_t skin : o.skin_vertices[pi])
            colours.insert(colours.end(), {static_cast<uint8_t>(label & 0xFF), static_cast<uint8_t>((label >> 8) & 0xFF),
                                           static_cast<uint8_t>(skin ? 255 : 0)});
          g.vbo_label = Buffer(GL_ARRAY_BUFFER, colours);
        }
        g.vbo_pos = Buffer(GL_ARRAY_BUFFER, part.positions);
        g.vbo_nrm = Buffer(GL_ARRAY_BUFFER, part.normals);
        g.vbo_col = Buffer(GL_ARRAY_BUFFER, part.colors);
        g.ibo = Buffer(GL_ELEMENT_ARRAY_BUFFER, part.triangles);
        g.index_count = static_cast<GLsizei>(part.triangles.size() * 3);
        g.color = o.material.color_given ? o.material.color : part.file_color.value_or(o.material.color);
        if (part.texture) {
          g.vbo_uv = Buffer(GL_ARRAY_BUFFER, part.uvs);
          glGenTextures(1, &g.texture);
          glBindTexture(GL_TEXTURE_2D, g.texture);
          glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
          glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
          glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
          glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
          glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
          // Image rows run top to bottom; OpenGL's t runs bottom to top, as do file UVs.
          std::vector<uint8_t> flipped(part.texture->rgb.size());
          const size_t row = static_cast<size_t>(part.texture->width) * 3;
          for (int y = 0; y < part.texture->height; ++y)
            std::copy_n(part.texture->rgb.data() + y * row, row,
                        flipped.data() + (part.texture->height - 1 - y) * row);
          glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB, part.texture->width, part.texture->height, 0, GL_RGB,
                       GL_UNSIGNED_BYTE, flipped.data());
          if (part.colors.empty()) g.color = Eigen::Vector3f::Ones();
        }
        gpu.push_back(g);
      }
      parts.push_back(std::move(gpu));
    }
    if (glGetError() != GL_NO_ERROR) throw RuntimeError("OpenGL: uploading meshes failed");
  }

  void UpdateMeshes(const std::vector<PosedMesh>& posed) {
    gl.MakeCurrent(1, 1);
    for (size_t o = 0; o < posed.size() && o < parts.size(); ++o)
      for (size_t p = 0; p < posed[o].positions.size() && p < parts[o].size(); ++p) {
        const auto& pos = posed[o].positions[p];
        const auto& nrm = posed[o].normals[p];
        glBindBuffer(GL_ARRAY_BUFFER, parts[o][p].vbo_pos);
        glBufferSubData(GL_ARRAY_BUFFER, 0, pos.size() * sizeof(pos[0]), pos.data());
        glBindBuffer(GL_ARRAY_BUFFER, parts[o][p].vbo_nrm);
        glBufferSubData(GL_ARRAY_BUFFER, 0, nrm.size() * sizeof(nrm[0]), nrm.data());
      }
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    if (glGetError() != GL_NO_ERROR) throw RuntimeError("OpenGL: updating skinned meshes failed");
  }

  void SetLights(const Eigen::Matrix4d& view, double exposure) {
    glEnable(GL_LIGHTING);
    const double level = scenario.light_level * exposure;
    const Eigen::Vector3f a = (scenario.ambient * level * scenario.ambient_color).cast<float>();
    const GLfloat ambient[] = {a.x(), a.y(), a.z(), 1.f};
    glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ambient);
    glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_TRUE);
    const GLfloat zero[] = {0, 0, 0, 1};
    for (int i = 0; i < 8; ++i) glDisable(GL_LIGHT0 + i);
    auto set = [&](int i, const Eigen::Vector3d& toward_light, double intensity, const Eigen::Vector3d& color) {
      const Eigen::Vector3f c = (intensity * level * color).cast<float>();
      const GLfloat pos[] = {static_cast<float>(toward_light.x()), static_cast<float>(toward_light.y()),
                             static_cast<float>(toward_light.z()), 0.f};
      const GLfloat diffuse[] = {c.x(), c.y(), c.z(), 1.f};
      glEnable(GL_LIGHT0 + i);
      glLightfv(GL_LIGHT0 + i, GL_POSITION, pos);
      glLightfv(GL_LIGHT0 + i, GL_DIFFUSE, diffuse);
      glLightfv(GL_LIGHT0 + i, GL_AMBIENT, zero);
      glLightfv(GL_LIGHT0 + i, GL_SPECULAR, zero);
    };
    glMatrixMode(GL_MODELVIEW);
    if (scenario.lights.empty()) {
      glLoadIdentity();  // a head light: from behind the camera along its axis
      set(0, Eigen::Vector3d(0, 0, 1), 0.8, Eigen::Vector3d::Ones());
    } else {
      glLoadMatrixd(view.data());
      for (size_t i = 0; i < scenario.lights.size(); ++i)
        set(static_cast<int>(i), -scenario.lights[i].direction, scenario.lights[i].intensity, scenario.lights[i].color);
    }
  }

  void Draw(const std::vector<Eigen::Isometry3d>& poses, const Eigen::Matrix4d& view, bool labels) {
    glEnableClientState(GL_VERTEX_ARRAY);
    for (size_t o = 0; o < parts.size(); ++o) {
      const Eigen::Matrix4d mv = view * poses[o].matrix();
      glMatrixMode(GL_MODELVIEW);
      glLoadMatrixd(mv.data());
      const unsigned label = static_cast<unsigned>(o + 1);
      const uint8_t skin = scenario.objects[o].material.skin ? 255 : 0;
      for (const GpuPart& p : parts[o]) {
        glBindBuffer(GL_ARRAY_BUFFER, p.vbo_pos);
        glVertexPointer(3, GL_FLOAT, 0, nullptr);
        const bool colours = !labels && p.vbo_col != 0;
        const bool textured = !labels && p.texture != 0;
        if (labels && p.vbo_label != 0) {
          glEnableClientState(GL_COLOR_ARRAY);
          glBindBuffer(GL_ARRAY_BUFFER, p.vbo_label);
          glColorPointer(3, GL_UNSIGNED_BYTE, 0, nullptr);
        } else if (labels) {
          glColor3ub(label & 0xFF, (label >> 8) & 0xFF, skin);
        } else {
          glEnableClientState(GL_NORMAL_ARRAY);
          glBindBuffer(GL_ARRAY_BUFFER, p.vbo_nrm);
          glNormalPointer(GL_FLOAT, 0, nullptr);
          if (colours) {
            glEnableClientState(GL_COLOR_ARRAY);
            glBindBuffer(GL_ARRAY_BUFFER, p.vbo_col);
            glColorPointer(3, GL_FLOAT, 0, nullptr);
          } else {
            glColor3f(p.color.x(), p.color.y(), p.color.z());
          }
          if (textured) {
            glEnable(GL_TEXTURE_2D);
            glBindTexture(GL_TEXTURE_2D, p.texture);
            glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
            glEnableClientState(GL_TEXTURE_COORD_ARRAY);
            glBindBuffer(GL_ARRAY_BUFFER, p.vbo_uv);
            glTexCoordPointer(2, GL_FLOAT, 0, nullptr);
          }
        }
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, p.ibo);
        glDrawElements(GL_TRIANGLES, p.index_count, GL_UNSIGNED_INT, nullptr);
        glDisableClientState(GL_NORMAL_ARRAY);
        glDisableClientState(GL_COLOR_ARRAY);
        glDisableClientState(GL_TEXTURE_COORD_ARRAY);
        glDisable(GL_TEXTURE_2D);
      }
    }
    glDisableClientState(GL_VERTEX_ARRAY);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
  }

  void Render(const PinholeCamera& native,
              const Eigen::Isometry3d& world_from_camera,
              const std::vector<Eigen::Isometry3d>& poses,
              RgbRender* out,
              int s,
              double exposure) {
    KINSIM_DEMAND(poses.size() == parts.size() && s >= 1 && s % 2 == 1);
    // The sample grid: native pixel u spans samples s u .. s u + s - 1, its centre at s u + s / 2.
    const PinholeCamera k = native.Supersampled(s);
    const int w = k.width, h = k.height, nw = native.width, nh = native.height;
    gl.MakeCurrent(w, h);
    glViewport(0, 0, w, h);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDisable(GL_CULL_FACE);
    glDisable(GL_DITHER);
    glDisable(GL_BLEND);
    glEnable(GL_NORMALIZE);
    glEnable(GL_COLOR_MATERIAL);
    glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
    glMatrixMode(GL_PROJECTION);
    const Eigen::Matrix4d proj = Projection(k, kNear, kFar);
    glLoadMatrixd(proj.data());
    // OpenCV camera (x right, y down, z forward) to OpenGL eye (x right, y up, z backward).
    const Eigen::Matrix4d flip = Eigen::Vector4d(1, -1, -1, 1).asDiagonal();
    const Eigen::Matrix4d view = flip * world_from_camera.inverse().matrix();

    if (out->rgb.width() != nw || out->rgb.height() != nh) {
      out->rgb = Image<Rgb8>(nw, nh);
      out->label = Image<uint16_t>(nw, nh);
      out->depth_m = Image<float>(nw, nh);
    }
    const bool skin = scenario.HasSkin();
    if (skin && (out->skin.width() != nw || out->skin.height() != nh)) out->skin = Image<uint8_t>(nw, nh);
    if (!skin) out->skin = Image<uint8_t>();
    readback.resize(static_cast<size_t>(w) * h * 4);
    depth_readback.resize(static_cast<size_t>(w) * h);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);

    // Pass 1: shaded colour.
    glClearColor(0.f, 0.f, 0.f, 1.f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glShadeModel(GL_SMOOTH);
    SetLights(view, exposure);
    Draw(poses, view, /*labels=*/false);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, readback.data());
    if (s == 1) {
      for (int v = 0; v < h; ++v) {
        const uint8_t* src = readback.data() + static_cast<size_t>(h - 1 - v) * w * 4;
        Rgb8* dst = out->rgb.row(v);
        for (int u = 0; u < w; ++u) dst[u] = Rgb8{src[4 * u], src[4 * u + 1], src[4 * u + 2]};
      }
    } else {
      const int n = s * s;
      for (int v = 0; v < nh; ++v) {
        Rgb8* dst = out->rgb.row(v);
        for (int u = 0; u < nw; ++u) {
          int sum[3] = {0, 0, 0};
          for (int y = s * v; y < s * v + s; ++y) {
            const uint8_t* src = readback.data() + (static_cast<size_t>(h - 1 - y) * w + s * u) * 4;
            for (int x = 0; x < s; ++x)
              for (int c = 0; c < 3; ++c) sum[c] += src[4 * x + c];
          }
          dst[u] = Rgb8{static_cast<uint8_t>((sum[0] + n / 2) / n), static_cast<uint8_t>((sum[1] + n / 2) / n),
                        static_cast<uint8_t>((sum[2] + n / 2) / n)};
        }
      }
    }

    // Pass 2: flat labels, and the z-buffer.
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glDisable(GL_LIGHTING);
    glShadeModel(GL_FLAT);
    Draw(poses, view, /*labels=*/true);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, readback.data());
    glReadPixels(0, 0, w, h, GL_DEPTH_COMPONENT, GL_FLOAT, depth_readback.data());
    const double a = (kFar + kNear) / (kFar - kNear), b = 2.0 * kFar * kNear / (kFar - kNear);
    for (int v = 0; v < nh; ++v) {
      const size_t src_row = static_cast<size_t>(h - 1 - (s * v + s / 2)) * w;
      uint16_t* lab = out->label.row(v);
      float* dep = out->depth_m.row(v);
      uint8_t* sk = skin ? out->skin.row(v) : nullptr;
      for (int u = 0; u < nw; ++u) {
        const size_t at = src_row + s * u + s / 2;
        const uint8_t* px = readback.data() + at * 4;
        lab[u] = static_cast<uint16_t>(px[0] | (px[1] << 8));
        if (sk) sk[u] = px[2] >= 128 ? 255 : 0;
        const double d = depth_readback[at];
        // Window depth d in [0, 1] back to eye-space z: z = b / (a - ndc), ndc = 2d - 1.
        dep[u] = d >= 1.0 ? 0.f : static_cast<float>(b / (a - (2.0 * d - 1.0)));
      }
    }
    if (glGetError() != GL_NO_ERROR) throw RuntimeError("OpenGL: rendering failed");
  }
};

void RgbRenderer::UpdateMeshes(const std::vector<PosedMesh>& posed) { impl_->UpdateMeshes(posed); }

Eigen::Matrix4d RgbRenderer::Projection(const PinholeCamera& k, double n, double f) {
  const double w = k.width, h = k.height;
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = 2.0 * k.fx / w;
  p(0, 2) = 1.0 - 2.0 * (k.cx + 0.5) / w;
  p(1, 1) = 2.0 * k.fy / h;
  p(1, 2) = 2.0 * (k.cy + 0.5) / h - 1.0;
  p(2, 2) = -(f + n) / (f - n);
  p(2, 3) = -2.0 * f * n / (f - n);
  p(3, 2) = -1.0;
  return p;
}

RgbRenderer::RgbRenderer(const Scenario& scenario) : impl_(std::make_unique<Impl>(scenario)) {}
RgbRenderer::~RgbRenderer() = default;

void RgbRenderer::Render(const PinholeCamera& k,
                         const Eigen::Isometry3d& world_from_camera,
                         const std::vector<Eigen::Isometry3d>& world_from_object,
                         RgbRender* out,
                         int supersample,
                         double exposure) {
  impl_->Render(k, world_from_camera, world_from_object, out, supersample, exposure);
}

}  // namespace kinsim::sim
