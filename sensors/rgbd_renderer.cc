#include "sensors/rgbd_renderer.h"

#include <GL/osmesa.h>
// osmesa.h includes GL/gl.h; libOSMesa itself exports the GL entry points, so this library links
// only against libOSMesa and never against libGL (glvnd's libGL would take the gl* symbols and
// dispatch them to no context).

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "sensors/procedural_texture.h"

namespace ipsim::sensors {
namespace {

/// Sets LP_NUM_THREADS=1 unless the environment already decides. llvmpipe reads it once, when
/// the first context of the process creates its screen, so it must happen before any context;
/// every renderer calls this before creating its context and setenv with overwrite = 0 is
/// idempotent, so no flag of our own is needed.
void PinLlvmpipeToOneThread() { setenv("LP_NUM_THREADS", "1", /*overwrite=*/0); }

/// One OSMesa context with its RGBA colour buffer and a 24-bit depth buffer. OSMesa contexts
/// and the current-context binding are library-wide state; this class owns a context for its
/// lifetime and makes it current on demand.
class OsMesaContext {
 public:
  OsMesaContext(int width, int height)
      : width_(width), height_(height), color_(4 * static_cast<size_t>(width) * height) {
    PinLlvmpipeToOneThread();
    // Ask for the depth buffer explicitly: OSMesaCreateContext's default is 16 bits (about
    // 0.2 mm steps at 1 m, 5 mm at 5 m), and a stencil buffer could pack the depth as Z24S8.
    const int attributes[] = {OSMESA_FORMAT,
                              OSMESA_RGBA,
                              OSMESA_DEPTH_BITS,
                              24,
                              OSMESA_STENCIL_BITS,
                              0,
                              OSMESA_ACCUM_BITS,
                              0,
                              OSMESA_PROFILE,
                              OSMESA_COMPAT_PROFILE,
                              0};
    context_ = OSMesaCreateContextAttribs(attributes, nullptr);
    if (context_ == nullptr) throw std::runtime_error("OSMesa could not create a GL context");
    MakeCurrent();
    GLint max_size[2] = {0, 0};
    OSMesaGetIntegerv(OSMESA_MAX_WIDTH, &max_size[0]);
    OSMesaGetIntegerv(OSMESA_MAX_HEIGHT, &max_size[1]);
    GLint depth_bits = 0;
    glGetIntegerv(GL_DEPTH_BITS, &depth_bits);
    if (width > max_size[0] || height > max_size[1] || depth_bits < 24) {
      OSMesaDestroyContext(context_);
      throw std::runtime_error("OSMesa context of " + std::to_string(width) + "x" +
                               std::to_string(height) + " with " + std::to_string(depth_bits) +
                               "-bit depth is unusable (max " + std::to_string(max_size[0]) + "x" +
                               std::to_string(max_size[1]) + ", at least 24 bits needed)");
    }
  }
  ~OsMesaContext() {
    // Unbind first so that the thread is not left with a dangling current context.
    if (OSMesaGetCurrentContext() == context_) OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
    OSMesaDestroyContext(context_);
  }
  OsMesaContext(const OsMesaContext&) = delete;
  OsMesaContext& operator=(const OsMesaContext&) = delete;

  /// Binds this context and its buffer to the calling thread. Called before every use because
  /// another renderer may have made its own context current in between.
  void MakeCurrent() {
    if (!TryMakeCurrent()) throw std::runtime_error("OSMesaMakeCurrent failed");
  }
  /// MakeCurrent for destructors: false if it failed.
  bool TryMakeCurrent() noexcept {
    return OSMesaMakeCurrent(context_, color_.data(), GL_UNSIGNED_BYTE, width_, height_);
  }

 private:
  int width_;
  int height_;
  std::vector<uint8_t> color_;  // OSMesa renders into this memory; it must outlive the context.
  OSMesaContext context_ = nullptr;
};

/// A mesh expanded into flat-shaded, unindexed triangle arrays as glDrawArrays takes them.
struct DrawArrays {
  std::vector<float> positions;  // 3 per vertex.
  std::vector<float> normals;    // 3 per vertex, the triangle's normal.
  std::vector<float> uv;         // 2 per vertex.
  RenderMesh::Texture texture = RenderMesh::kNone;
  Eigen::Vector3f color;
  GLsizei count = 0;
};

DrawArrays Expand(const RenderMesh& mesh, size_t index) {
  const int n = static_cast<int>(mesh.vertices.size());
  if (!mesh.uv.empty() && mesh.uv.size() != mesh.vertices.size())
    throw std::invalid_argument("mesh " + std::to_string(index) + " has " +
                                std::to_string(mesh.uv.size()) + " uv for " + std::to_string(n) +
                                " vertices");
  DrawArrays arrays;
  arrays.texture = mesh.texture;
  arrays.color = mesh.color;
  for (const Eigen::Vector3i& triangle : mesh.triangles) {
    for (int k = 0; k < 3; ++k)
      if (triangle[k] < 0 || triangle[k] >= n)
        throw std::invalid_argument("mesh " + std::to_string(index) +
                                    " has a triangle with vertex " + std::to_string(triangle[k]) +
                                    " of " + std::to_string(n));
    const Eigen::Vector3f& a = mesh.vertices[triangle[0]];
    const Eigen::Vector3f& b = mesh.vertices[triangle[1]];
    const Eigen::Vector3f& c = mesh.vertices[triangle[2]];
    Eigen::Vector3f normal = (b - a).cross(c - a);
    const float area2 = normal.norm();
    if (!(area2 > 0.0f)) continue;  // Degenerate: covers no pixel, and has no normal.
    normal /= area2;
    int axis = 0;  // The mesh axis the normal is closest to, for box projection.
    normal.cwiseAbs().maxCoeff(&axis);
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3f& p = mesh.vertices[triangle[k]];
      arrays.positions.insert(arrays.positions.end(), {p.x(), p.y(), p.z()});
      arrays.normals.insert(arrays.normals.end(), {normal.x(), normal.y(), normal.z()});
      if (!mesh.uv.empty()) {
        arrays.uv.insert(arrays.uv.end(), {mesh.uv[triangle[k]].x(), mesh.uv[triangle[k]].y()});
      } else {
        const float s = p[(axis + 1) % 3] / mesh.texture_tile_m;
        const float t = p[(axis + 2) % 3] / mesh.texture_tile_m;
        arrays.uv.insert(arrays.uv.end(), {s, t});
      }
    }
  }
  arrays.count = static_cast<GLsizei>(arrays.positions.size() / 3);
  return arrays;
}

/// The OpenGL projection matrix of a pinhole camera, column-major as glLoadMatrixd takes it, for
/// the OpenGL eye frame E (x right, y up, z backward). It maps eye coordinates to clip
/// coordinates so that, after the viewport transform of a width x height viewport, a point at
/// pixel (u, v) of the intrinsics (rows from the top) lands at window coordinates
/// (u + 0.5, height - v - 0.5): OpenGL's window origin is the bottom-left corner of the bottom-left
/// pixel, whose centre is therefore at (0.5, 0.5), whereas the intrinsics put pixel centres at
/// integers, rows counted from the top.
Eigen::Matrix4d ProjectionMatrix(const common::CameraIntrinsics& k) {
  const double w = k.width, h = k.height, n = k.near, f = k.far;
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  P(0, 0) = 2.0 * k.fx / w;
  P(0, 2) = 1.0 - 2.0 * (k.cx + 0.5) / w;
  P(1, 1) = 2.0 * k.fy / h;
  P(1, 2) = 2.0 * (k.cy + 0.5) / h - 1.0;
  P(2, 2) = -(f + n) / (f - n);
  P(2, 3) = -2.0 * f * n / (f - n);
  P(3, 2) = -1.0;
  return P;
}

/// X_EC: the OpenGL eye frame E shares its origin with the vision camera frame C, with y and z
/// reversed.
Eigen::Matrix4d EyeFromCamera() { return Eigen::Vector4d(1.0, -1.0, -1.0, 1.0).asDiagonal(); }

Eigen::Matrix4d Homogeneous(const common::Pose& X) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = X.R;
  T.topRightCorner<3, 1>() = X.p;
  return T;
}

}  // namespace

class RgbdRenderer::Impl {
 public:
  Impl(const common::CameraIntrinsics& intrinsics, const RenderOptions& options)
      : intrinsics_(intrinsics), options_(options), context_(intrinsics.width, intrinsics.height) {
    CreateTextures();
  }
  ~Impl() {
    // Textures belong to the context, which is destroyed right after; deleting them first keeps
    // the context's memory from growing if Mesa ever shares texture objects between contexts.
    if (context_.TryMakeCurrent())
      glDeleteTextures(static_cast<GLsizei>(std::size(textures_)), textures_);
  }

  const common::CameraIntrinsics& intrinsics() const { return intrinsics_; }

  void SetScene(const std::vector<RenderMesh>& meshes) {
    std::vector<DrawArrays> arrays;
    arrays.reserve(meshes.size());
    for (size_t i = 0; i < meshes.size(); ++i) arrays.push_back(Expand(meshes[i], i));
    scene_ = std::move(arrays);
  }

  common::RgbdFrame Render(const common::Pose& X_WC, const std::vector<common::Pose>& X_WM) {
    if (X_WM.size() != scene_.size())
      throw std::invalid_argument("Render got " + std::to_string(X_WM.size()) +
                                  " mesh poses for a scene of " + std::to_string(scene_.size()) +
                                  " meshes");
    context_.MakeCurrent();
    const int w = intrinsics_.width, h = intrinsics_.height;
    SetFixedState();
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

    const Eigen::Matrix4d X_EW = EyeFromCamera() * Homogeneous(X_WC.inverse());
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_NORMAL_ARRAY);
    glEnableClientState(GL_TEXTURE_COORD_ARRAY);
    for (size_t i = 0; i < scene_.size(); ++i) {
      const DrawArrays& mesh = scene_[i];
      if (mesh.count == 0) continue;
      const Eigen::Matrix4d X_EM = X_EW * Homogeneous(X_WM[i]);
      glLoadMatrixd(X_EM.data());  // Eigen is column-major, as OpenGL.
      if (mesh.texture == RenderMesh::kNone) {
        glDisable(GL_TEXTURE_2D);
      } else {
        glEnable(GL_TEXTURE_2D);
        glBindTexture(GL_TEXTURE_2D, textures_[mesh.texture]);
      }
      glColor3f(mesh.color.x(), mesh.color.y(), mesh.color.z());
      glVertexPointer(3, GL_FLOAT, 0, mesh.positions.data());
      glNormalPointer(GL_FLOAT, 0, mesh.normals.data());
      glTexCoordPointer(2, GL_FLOAT, 0, mesh.uv.data());
      glDrawArrays(GL_TRIANGLES, 0, mesh.count);
    }
    glDisableClientState(GL_VERTEX_ARRAY);
    glDisableClientState(GL_NORMAL_ARRAY);
    glDisableClientState(GL_TEXTURE_COORD_ARRAY);
    // llvmpipe rasterizes asynchronously (queued scenes); the buffers hold the frame only once
    // all queued work is done.
    glFinish();

    // Read-back buffers are kept between frames: allocating them anew costs fresh pages.
    std::vector<uint8_t>& rgb_up = rgb_bottom_up_;
    std::vector<float>& depth_up = depth_bottom_up_;
    rgb_up.resize(3 * static_cast<size_t>(w) * h);
    depth_up.resize(static_cast<size_t>(w) * h);
    // Rows of 3 bytes per pixel are not 4-byte aligned for every width; the default pack
    // alignment of 4 would pad them.
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, rgb_up.data());
    // As GL_FLOAT the 24-bit depth comes back as d / (2^24 - 1) whatever the buffer's packing
    // (Z24X8 or X8Z24), which OSMesaGetDepthBuffer would expose raw.
    glReadPixels(0, 0, w, h, GL_DEPTH_COMPONENT, GL_FLOAT, depth_up.data());
    if (const GLenum error = glGetError(); error != GL_NO_ERROR)
      throw std::runtime_error("OpenGL error " + std::to_string(error) + " while rendering");

    common::RgbdFrame image;
    image.width = w;
    image.height = h;
    image.rgb.resize(rgb_up.size());
    image.depth_m.resize(depth_up.size());
    const double n = intrinsics_.near, f = intrinsics_.far;
    for (int v = 0; v < h; ++v) {
      // OpenGL's row 0 is the bottom row; the image's row 0 is the top.
      const size_t gl_row = static_cast<size_t>(h - 1 - v) * w, row = static_cast<size_t>(v) * w;
      std::copy_n(&rgb_up[3 * gl_row], 3 * w, &image.rgb[3 * row]);
      for (int u = 0; u < w; ++u) {
        const float window_z = depth_up[gl_row + u];
        if (window_z >= 1.0f) {  // The cleared value: nothing drawn here.
          image.depth_m[row + u] = std::numeric_limits<float>::quiet_NaN();
          continue;
        }
        // Invert the perspective depth mapping: window z in [0, 1] -> NDC z -> eye depth.
        const double ndc_z = 2.0 * window_z - 1.0;
        image.depth_m[row + u] = static_cast<float>(2.0 * f * n / ((f + n) - ndc_z * (f - n)));
      }
    }
    return image;
  }

 private:
  /// The whole fixed-function state, set before every frame so that no earlier frame or other
  /// user of the context can leave something behind.
  void SetFixedState() {
    const int w = intrinsics_.width, h = intrinsics_.height;
    glViewport(0, 0, w, h);
    glDepthRange(0.0, 1.0);
    const auto& bg = options_.background_rgb;
    glClearColor(bg[0] / 255.0f, bg[1] / 255.0f, bg[2] / 255.0f, 1.0f);
    glClearDepth(1.0);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glDisable(GL_CULL_FACE);
    glDisable(GL_BLEND);
    // Dithering would make 8-bit colour depend on the pixel position in a way that no camera does.
    glDisable(GL_DITHER);
    glDisable(GL_POLYGON_SMOOTH);
    glShadeModel(GL_FLAT);

    glMatrixMode(GL_PROJECTION);
    const Eigen::Matrix4d P = ProjectionMatrix(intrinsics_);
    glLoadMatrixd(P.data());
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();

    // The light's position is transformed by the modelview matrix current at glLightfv: with the
    // identity it is given in the eye frame E, which turns with the camera.
    const Lighting& light = options_.lighting;
    const Eigen::Vector3f d_C = light.direction_C.normalized().cast<float>();
    const GLfloat towards_light_E[4] = {-d_C.x(), d_C.y(), d_C.z(), 0.0f};  // -R_EC d_C.
    const GLfloat d = static_cast<GLfloat>(light.diffuse), a = static_cast<GLfloat>(light.ambient);
    const GLfloat diffuse[4] = {d, d, d, 1.0f};
    const GLfloat none[4] = {0.0f, 0.0f, 0.0f, 1.0f};
    const GLfloat ambient[4] = {a, a, a, 1.0f};
    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    glLightfv(GL_LIGHT0, GL_POSITION, towards_light_E);
    glLightfv(GL_LIGHT0, GL_DIFFUSE, diffuse);
    glLightfv(GL_LIGHT0, GL_AMBIENT, none);
    glLightfv(GL_LIGHT0, GL_SPECULAR, none);
    glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ambient);
    // Meshes from files have arbitrary winding: light back faces with the reversed normal.
    glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_TRUE);
    glEnable(GL_COLOR_MATERIAL);
    glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
    const GLfloat no_specular[4] = {0.0f, 0.0f, 0.0f, 1.0f};
    glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, no_specular);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
  }

  /// Uploads every procedural texture with a mipmap chain built here (rather than by the driver)
  /// so that the filtered texels are ours and do not depend on Mesa's mipmap generator.
  void CreateTextures() {
    glGenTextures(static_cast<GLsizei>(std::size(textures_)), textures_);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    for (int t = 0; t < static_cast<int>(std::size(textures_)); ++t) {
      glBindTexture(GL_TEXTURE_2D, textures_[t]);
      TextureImage level = MakeTexture(static_cast<RenderMesh::Texture>(t));
      for (int l = 0;; ++l) {
        glTexImage2D(GL_TEXTURE_2D, l, GL_RGB8, level.size, level.size, 0, GL_RGB, GL_UNSIGNED_BYTE,
                     level.rgb.data());
        if (level.size == 1) break;
        level = Downsample(level);
      }
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    }
    if (const GLenum error = glGetError(); error != GL_NO_ERROR)
      throw std::runtime_error("OpenGL error " + std::to_string(error) + " creating textures");
  }

  common::CameraIntrinsics intrinsics_;
  RenderOptions options_;
  OsMesaContext context_;
  GLuint textures_[RenderMesh::kChecker + 1] = {};  // Indexed by RenderMesh::Texture.
  std::vector<DrawArrays> scene_;
  std::vector<uint8_t> rgb_bottom_up_;  // glReadPixels' colour, OpenGL row order.
  std::vector<float> depth_bottom_up_;  // glReadPixels' window z, OpenGL row order.
};

namespace {

void CheckIntrinsics(const common::CameraIntrinsics& k) {
  if (k.width <= 0 || k.height <= 0)
    throw std::invalid_argument("camera size " + std::to_string(k.width) + "x" +
                                std::to_string(k.height) + " is not positive");
  if (!(k.fx > 0.0) || !(k.fy > 0.0))
    throw std::invalid_argument("camera focal lengths must be positive");
  if (!(k.near > 0.0) || !(k.far > k.near))
    throw std::invalid_argument("camera clip planes must satisfy 0 < near < far");
}

/// Checks before constructing Impl, so that no context is created for impossible intrinsics.
const common::CameraIntrinsics& Checked(const common::CameraIntrinsics& k) {
  CheckIntrinsics(k);
  return k;
}

}  // namespace

RgbdRenderer::RgbdRenderer(const common::CameraIntrinsics& intrinsics, const RenderOptions& options)
    : impl_(std::make_unique<Impl>(Checked(intrinsics), options)) {}
RgbdRenderer::~RgbdRenderer() = default;
RgbdRenderer::RgbdRenderer(RgbdRenderer&&) noexcept = default;
RgbdRenderer& RgbdRenderer::operator=(RgbdRenderer&&) noexcept = default;

const common::CameraIntrinsics& RgbdRenderer::intrinsics() const { return impl_->intrinsics(); }

void RgbdRenderer::SetScene(const std::vector<RenderMesh>& meshes) { impl_->SetScene(meshes); }

common::RgbdFrame RgbdRenderer::Render(const common::Pose& X_WC,
                                       const std::vector<common::Pose>& X_WM) {
  return impl_->Render(X_WC, X_WM);
}

}  // namespace ipsim::sensors
