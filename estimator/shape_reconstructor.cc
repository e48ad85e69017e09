#include "estimator/shape_reconstructor.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <iterator>
#include <limits>
#include <optional>
#include <set>
#include <stdexcept>
#include <utility>

#include <Eigen/SVD>

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <CGAL/jet_smooth_point_set.h>

#include "world/contact_geometry.h"

namespace ipsim::estimator {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalPoint = Kernel::Point_3;

using VertexBase = CGAL::Triangulation_vertex_base_with_info_3<std::size_t, Kernel>;
using Delaunay = CGAL::Delaunay_triangulation_3<
    Kernel, CGAL::Triangulation_data_structure_3<VertexBase,
                                                 CGAL::Delaunay_triangulation_cell_base_3<Kernel>>>;

bool Ignored(const std::vector<std::uint8_t>& ignore, std::size_t pixel) {
  return !ignore.empty() && ignore[pixel] != 0;
}

/// A cell of edge `edge` (index per axis, from the origin) packed into one key: 21 bits per
/// axis, ±4 km at a 4-mm cell, far beyond anything a camera sees.
std::int64_t PackCell(const Eigen::Matrix<std::int64_t, 3, 1>& cell) {
  constexpr std::int64_t kOffset = 1 << 20;
  const auto bits = [](std::int64_t i) {
    return std::clamp(i + kOffset, std::int64_t{0}, 2 * kOffset - 1);
  };
  return (bits(cell.x()) << 42) | (bits(cell.y()) << 21) | bits(cell.z());
}

Eigen::Matrix<std::int64_t, 3, 1> CellOf(const Eigen::Vector3d& p, double edge) {
  return (p / edge).array().floor().cast<std::int64_t>();
}

/// The index into a strided image (every `stride`-th pixel of every stride-th row) of the pixel
/// that p_C projects to; false if p_C is not in front of the camera or falls outside the image.
bool StridedPixel(const common::CameraIntrinsics& intrinsics, int stride,
                  const Eigen::Vector3d& p_C, std::size_t* index) {
  if (p_C.z() <= intrinsics.near) return false;
  const int width = (intrinsics.width + stride - 1) / stride;
  const int height = (intrinsics.height + stride - 1) / stride;
  const Eigen::Vector2d uv = intrinsics.Project(p_C) / stride;
  const int su = static_cast<int>(std::lround(uv.x()));
  const int sv = static_cast<int>(std::lround(uv.y()));
  if (su < 0 || sv < 0 || su >= width || sv >= height) return false;
  *index = static_cast<std::size_t>(sv) * width + su;
  return true;
}

/// The point of pixel (u, v) at depth z, in C.
Eigen::Vector3d BackProject(const common::CameraIntrinsics& camera, int u, int v, double z) {
  return {(u - camera.cx) * z / camera.fx, (v - camera.cy) * z / camera.fy, z};
}

/// Where the ray o + t d (t >= 0) enters and leaves the box: *enter < *leave where it crosses
/// it. A direction component of 0 crosses that axis's slab only from within it.
void RayThroughBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                   const Eigen::AlignedBox3d& box, double* enter, double* leave) {
  *enter = 0.0;
  *leave = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) {
      if (o[a] < box.min()[a] || o[a] > box.max()[a]) *leave = -1.0;
      continue;
    }
    const double t0 = (box.min()[a] - o[a]) / d[a], t1 = (box.max()[a] - o[a]) / d[a];
    *enter = std::max(*enter, std::min(t0, t1));
    *leave = std::min(*leave, std::max(t0, t1));
  }
}

/// Per pixel of a strided image (every `stride`-th pixel of every stride-th row), the depth at
/// which its ray first meets `mesh_C` (camera frame C), infinity where it does not: the mesh's
/// triangles rasterized with perspective-correct depth.
std::vector<float> NearestSurfaceDepth(const common::CameraIntrinsics& intrinsics, int stride,
                                       int width, int height, const world::TriangleMesh& mesh_C) {
  std::vector<float> depth(static_cast<std::size_t>(width) * height,
                           std::numeric_limits<float>::infinity());
  for (const Eigen::Vector3i& t : mesh_C.triangles) {
    Eigen::Vector2d uv[3];
    double inverse_z[3];
    bool in_front = true;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& p = mesh_C.vertices[t[k]];
      in_front = in_front && p.z() > intrinsics.near;
      if (!in_front) break;
      uv[k] = intrinsics.Project(p) / stride;
      inverse_z[k] = 1.0 / p.z();
    }
    if (!in_front) continue;
    const double area =
        (uv[1] - uv[0]).x() * (uv[2] - uv[0]).y() - (uv[1] - uv[0]).y() * (uv[2] - uv[0]).x();
    if (std::abs(area) < 1e-12) continue;
    const int su0 =
        std::max(0, static_cast<int>(std::ceil(std::min({uv[0].x(), uv[1].x(), uv[2].x()}))));
    const int su1 = std::min(
        width - 1, static_cast<int>(std::floor(std::max({uv[0].x(), uv[1].x(), uv[2].x()}))));
    const int sv0 =
        std::max(0, static_cast<int>(std::ceil(std::min({uv[0].y(), uv[1].y(), uv[2].y()}))));
    const int sv1 = std::min(
        height - 1, static_cast<int>(std::floor(std::max({uv[0].y(), uv[1].y(), uv[2].y()}))));
    for (int sv = sv0; sv <= sv1; ++sv)
      for (int su = su0; su <= su1; ++su) {
        const Eigen::Vector2d q(su, sv);
        const auto edge = [&](int a, int b) {
          return ((uv[b] - uv[a]).x() * (q - uv[a]).y() - (uv[b] - uv[a]).y() * (q - uv[a]).x()) /
                 area;
        };
        const double w0 = edge(1, 2), w1 = edge(2, 0), w2 = edge(0, 1);
        if (w0 < 0.0 || w1 < 0.0 || w2 < 0.0) continue;
        const float z =
            static_cast<float>(1.0 / (w0 * inverse_z[0] + w1 * inverse_z[1] + w2 * inverse_z[2]));
        float& nearest = depth[static_cast<std::size_t>(sv) * width + su];
        nearest = std::min(nearest, z);
      }
  }
  return depth;
}

}  // namespace

ShapeReconstructor::ShapeReconstructor(const common::CameraCalibration& camera,
                                       ShapeOptions options)
    : intrinsics_(camera.intrinsics),
      X_WC_(camera.X_WC.ToIsometry()),
      options_(options),
      strided_width_((camera.intrinsics.width + options.pixel_stride - 1) / options.pixel_stride),
      strided_height_((camera.intrinsics.height + options.pixel_stride - 1) / options.pixel_stride),
      farthest_seen_(options.unseen_confirm_frames) {}

std::int64_t ShapeReconstructor::CellKey(const Eigen::Vector3d& p) const {
  return PackCell(CellOf(p, options_.voxel_m));
}

bool ShapeReconstructor::StridedIndex(const Eigen::Vector3d& p_C, std::size_t* index) const {
  return StridedPixel(intrinsics_, options_.pixel_stride, p_C, index);
}

bool ShapeReconstructor::IsKeyframe(const BodyCloud& cloud, const Eigen::Isometry3d& X_CB) const {
  if (cloud.num_keyframes == 0) return true;
  const Eigen::Isometry3d X_last_now = cloud.X_CB_last_keyframe.inverse() * X_CB;
  const double angle = Eigen::AngleAxisd(X_last_now.linear()).angle();
  return X_last_now.translation().norm() >= options_.keyframe_translation_m ||
         angle >= options_.keyframe_rotation_rad;
}

std::vector<std::uint8_t> ShapeReconstructor::StridedColor(const common::RgbdFrame& frame) const {
  const int stride = options_.pixel_stride;
  std::vector<std::uint8_t> rgb;
  for (int v = 0; v < frame.height; v += stride)
    for (int u = 0; u < frame.width; u += stride)
      for (int c = 0; c < 3; ++c) rgb.push_back(frame.color(u, v, c));
  return rgb;
}

bool ShapeReconstructor::MovedWithBody(const BodyCloud& cloud, const Eigen::Vector3d& p_B,
                                       const Eigen::Vector3d& p_C, int u, int v,
                                       const std::uint8_t* rgb) const {
  if (!(options_.texture_shift_m > 0.0)) return false;
  const int stride = options_.pixel_stride;
  auto color_matches = [&](const std::vector<std::uint8_t>& colors, std::size_t index) {
    int difference = 0;
    for (int c = 0; c < 3; ++c) difference += std::abs(int(colors[3 * index + c]) - int(rgb[c]));
    return difference <= options_.texture_color_tolerance;
  };
  // The latest earlier keyframe (the last one is this frame's) from which it moved far enough.
  for (std::size_t j = cloud.keyframe_depths.size() - 1; j-- > 0;) {
    const BodyView& keyframe = cloud.keyframe_depths[j];
    const Eigen::Vector3d p_C_then = keyframe.X_CB * p_B;
    if ((p_C_then - p_C).norm() < options_.texture_shift_m) continue;
    std::size_t carried = 0;
    if (!StridedIndex(p_C_then, &carried)) return false;
    const float z_carried = keyframe.depth_m[carried];
    if (!std::isfinite(z_carried) ||
        std::abs(z_carried - p_C_then.z()) >= ChangeThreshold(z_carried) ||
        !color_matches(keyframe.rgb, carried))
      return false;
    const std::size_t here = static_cast<std::size_t>(v / stride) * strided_width_ + u / stride;
    const float z_here = keyframe.depth_m[here];
    const bool static_matches = std::isfinite(z_here) &&
                                std::abs(z_here - p_C.z()) < ChangeThreshold(p_C.z()) &&
                                color_matches(keyframe.rgb, here);
    return !static_matches;
  }
  return false;
}

std::vector<float> ShapeReconstructor::StridedDepth(const common::RgbdFrame& frame,
                                                    const std::vector<std::uint8_t>& ignore) const {
  const int stride = options_.pixel_stride;
  std::vector<float> depth;
  depth.reserve(static_cast<std::size_t>(strided_width_) * strided_height_);
  for (int v = 0; v < frame.height; v += stride) {
    for (int u = 0; u < frame.width; u += stride) {
      const std::size_t pixel = static_cast<std::size_t>(v) * frame.width + u;
      depth.push_back(Ignored(ignore, pixel) ? std::numeric_limits<float>::quiet_NaN()
                                             : frame.depth_m[pixel]);
    }
  }
  return depth;
}

void ShapeReconstructor::AddFrame(const common::RgbdFrame& frame,
                                  const std::vector<std::uint8_t>* ignore,
                                  const RigidBodyTracker& tracker,
                                  const std::vector<TrackedFeature>& features) {
  const std::vector<RigidBodyEstimate>& bodies = tracker.bodies();
  if (!options_.enabled) return;
  const std::size_t pixels = static_cast<std::size_t>(intrinsics_.width) * intrinsics_.height;
  if (frame.width != intrinsics_.width || frame.height != intrinsics_.height ||
      frame.depth_m.size() != pixels)
    throw std::invalid_argument("shape reconstruction: a frame not of the camera's size");
  if (ignore && !ignore->empty() && ignore->size() != pixels)
    throw std::invalid_argument("shape reconstruction: a robot mask not of the camera's size");
  const std::vector<std::uint8_t> no_ignore;
  const std::vector<std::uint8_t>& mask = ignore ? *ignore : no_ignore;
  // Only the depth is kept of the reference and the latest frame.
  auto depth_only = [](const common::RgbdFrame& f) {
    common::RgbdFrame depth;
    depth.time = f.time;
    depth.width = f.width;
    depth.height = f.height;
    depth.depth_m = f.depth_m;
    return depth;
  };
  if (!has_reference_) {
    reference_ = depth_only(frame);
    reference_ignore_ = mask;
    has_reference_ = true;
  }
  latest_ = depth_only(frame);
  latest_ignore_ = mask;
  if (options_.unseen_space) farthest_seen_.Add(StridedDepth(frame, mask));

  // The moving bodies that reached a keyframe, with their supporting features' positions.
  struct Keyframe {
    int body;
    Eigen::Isometry3d X_BC;
    Eigen::Vector3d p_BCo;  // The camera's position in B.
  };
  std::vector<Keyframe> keyframes;
  std::map<int, int> keyframe_of_body;
  for (const RigidBodyEstimate& body : bodies) {
    if (body.id == 0) continue;
    BodyCloud& cloud = clouds_[body.id];
    if (!IsKeyframe(cloud, body.X_CB)) continue;
    if (cloud.num_keyframes == 0) {
      // The rebuilt poses start at rest if their oldest two agree: the part held still from
      // then back to the reference frame (parts do not move by themselves).
      const std::vector<std::pair<double, Eigen::Isometry3d>> poses = tracker.RecentPoses(body.id);
      if (poses.size() >= 2) {
        const Eigen::Isometry3d step = poses[0].second.inverse() * poses[1].second;
        cloud.has_rest_pose =
            step.translation().norm() < 0.003 && Eigen::AngleAxisd(step.linear()).angle() < 0.01;
        cloud.X_CB_rest = poses[0].second;
      }
    }
    cloud.X_CB_last_keyframe = body.X_CB;
    ++cloud.num_keyframes;
    if (cloud.keyframe_depths.size() == kMaxKeyframeDepths) {
      // Thin to every second one, so that the kept ones still span the whole motion.
      std::vector<BodyView> thinned;
      for (std::size_t i = 0; i < cloud.keyframe_depths.size(); i += 2)
        thinned.push_back(std::move(cloud.keyframe_depths[i]));
      cloud.keyframe_depths = std::move(thinned);
    }
    cloud.keyframe_depths.push_back({body.X_CB, StridedDepth(frame, mask), StridedColor(frame)});
    keyframe_of_body[body.id] = static_cast<int>(keyframes.size());
    keyframes.push_back({body.id, body.X_CB.inverse(), body.X_CB.inverse().translation()});
  }
  if (keyframes.empty()) return;
  std::map<int, int> body_of_feature;
  for (const RigidBodyEstimate& body : bodies)
    for (int id : body.feature_ids) body_of_feature[id] = body.id;
  // Supporting features of every moving body, so a changed pixel can be told whose it is.
  std::vector<std::pair<Eigen::Vector3d, int>> moving_features;
  for (const TrackedFeature& feature : features) {
    if (!feature.has_depth) continue;
    const auto found = body_of_feature.find(feature.id);
    if (found == body_of_feature.end() || found->second == 0) continue;
    moving_features.emplace_back(feature.p_CF, found->second);
  }
  if (moving_features.empty()) return;

  const double max_feature_distance_squared =
      options_.max_feature_distance_m * options_.max_feature_distance_m;
  const int stride = options_.pixel_stride;
  for (int v = 0; v < frame.height; v += stride) {
    for (int u = 0; u < frame.width; u += stride) {
      const std::size_t pixel = static_cast<std::size_t>(v) * frame.width + u;
      const float z = frame.depth_m[pixel];
      const float z_reference = reference_.depth_m[pixel];
      if (!std::isfinite(z) || Ignored(mask, pixel)) continue;
      // Nearer than the first frame showed, or seen where the first frame saw nothing; else
      // the texture must tell (below).
      const bool nearer =
          !std::isfinite(z_reference) || z < z_reference - ChangeThreshold(z_reference);
      if (!nearer && !(options_.texture_shift_m > 0.0)) continue;
      const Eigen::Vector3d p_C = BackProject(intrinsics_, u, v, z);
      double best = max_feature_distance_squared;
      int best_body = 0;
      for (const auto& [p_CF, body] : moving_features) {
        const double d = (p_CF - p_C).squaredNorm();
        if (d < best) {
          best = d;
          best_body = body;
        }
      }
      const auto keyframe = keyframe_of_body.find(best_body);
      if (keyframe == keyframe_of_body.end()) continue;
      const Keyframe& k = keyframes[keyframe->second];
      const Eigen::Vector3d p_B = k.X_BC * p_C;
      BodyCloud& cloud = clouds_[k.body];
      if (!nearer && !MovedWithBody(cloud, p_B, p_C, u, v, &frame.rgb[3 * pixel])) continue;
      Cell& cell = cloud.cells[CellKey(p_B)];
      cell.sum += p_B;
      cell.view_sum += k.p_BCo;
      ++cell.count;
      if (cell.last_keyframe != cloud.num_keyframes) {
        cell.last_keyframe = cloud.num_keyframes;
        ++cell.keyframes;
      }
    }
  }
}

void FarthestSeenDepth::Add(std::vector<float> depth) {
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  if (farthest_.empty()) farthest_.assign(depth.size(), kNaN);
  if (depth.size() != farthest_.size())
    throw std::invalid_argument("farthest seen depth: a frame of another size");
  const std::size_t needed = static_cast<std::size_t>(std::max(1, confirm_frames_)) - 1;
  if (recent_.size() >= needed) {
    for (std::size_t i = 0; i < depth.size(); ++i) {
      // What every one of the successive frames saw at least this far: a single noisy far
      // reading does not open space that a surface fills.
      float confirmed = depth[i] > 0.0f ? depth[i] : kNaN;
      for (const std::vector<float>& recent : recent_)
        confirmed = recent[i] > 0.0f ? std::min(confirmed, recent[i]) : kNaN;
      if (std::isfinite(confirmed) && !(confirmed <= farthest_[i])) farthest_[i] = confirmed;
    }
  }
  if (needed == 0) return;
  recent_.push_back(std::move(depth));
  if (recent_.size() > needed) recent_.erase(recent_.begin());
}

void FarthestSeenDepth::ExtendTo(std::size_t pixel, float depth_m) {
  if (pixel >= farthest_.size()) return;
  if (!(farthest_[pixel] >= depth_m)) farthest_[pixel] = depth_m;
}

void ShapeReconstructor::AddFreeBox(const Eigen::Isometry3d& X_CF,
                                    const Eigen::AlignedBox3d& box_F) {
  if (!options_.enabled || !options_.unseen_space || !has_reference_ || box_F.isEmpty()) return;
  // The pixels its corners project to.
  double u_min = 1e300, u_max = -1e300, v_min = 1e300, v_max = -1e300;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d p_C =
        X_CF * box_F.corner(static_cast<Eigen::AlignedBox3d::CornerType>(corner));
    if (p_C.z() <= intrinsics_.near) return;
    const Eigen::Vector2d uv = intrinsics_.Project(p_C);
    u_min = std::min(u_min, uv.x());
    u_max = std::max(u_max, uv.x());
    v_min = std::min(v_min, uv.y());
    v_max = std::max(v_max, uv.y());
  }
  const int stride = options_.pixel_stride;
  const int su0 = std::max(0, static_cast<int>(std::floor(u_min / stride)));
  const int su1 = std::min(strided_width_ - 1, static_cast<int>(std::ceil(u_max / stride)));
  const int sv0 = std::max(0, static_cast<int>(std::floor(v_min / stride)));
  const int sv1 = std::min(strided_height_ - 1, static_cast<int>(std::ceil(v_max / stride)));
  const Eigen::Isometry3d X_FC = X_CF.inverse();
  const Eigen::Vector3d o_F = X_FC.translation();
  for (int sv = sv0; sv <= sv1; ++sv) {
    for (int su = su0; su <= su1; ++su) {
      // The ray through the pixel at unit depth, and where it crosses the box's slabs (its
      // parameter is the depth).
      const Eigen::Vector3d d_C = BackProject(intrinsics_, su * stride, sv * stride, 1.0);
      const Eigen::Vector3d d_F = X_FC.linear() * d_C;
      double enter = 0.0, leave = 0.0;
      RayThroughBox(o_F, d_F, box_F, &enter, &leave);
      if (leave > enter && leave > 0.0)
        farthest_seen_.ExtendTo(static_cast<std::size_t>(sv) * strided_width_ + su,
                                static_cast<float>(leave));
    }
  }
}

std::vector<float> FillNeverSeen(std::vector<float> farthest, int width, int height,
                                 int max_rings) {
  if (farthest.size() != static_cast<std::size_t>(width) * height) return farthest;
  for (int ring = 0; ring < max_rings; ++ring) {
    const std::vector<float> before = farthest;
    bool filled_any = false;
    for (int v = 0; v < height; ++v)
      for (int u = 0; u < width; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * width + u;
        if (std::isfinite(before[i])) continue;
        float least = std::numeric_limits<float>::infinity();
        for (int dv = -1; dv <= 1; ++dv)
          for (int du = -1; du <= 1; ++du) {
            const int nu = u + du, nv = v + dv;
            if ((du == 0 && dv == 0) || nu < 0 || nv < 0 || nu >= width || nv >= height) continue;
            const float n = before[static_cast<std::size_t>(nv) * width + nu];
            if (std::isfinite(n)) least = std::min(least, n);
          }
        if (std::isfinite(least)) {
          farthest[i] = least;
          filled_any = true;
        }
      }
    if (!filled_any) break;
  }
  return farthest;
}

world::SignedDistanceGrid UnseenSpaceSolid(const common::CameraIntrinsics& intrinsics, int width,
                                           int height, const std::vector<float>& farthest_m,
                                           const Eigen::AlignedBox3d& near_C,
                                           const ShapeOptions& options) {
  if (farthest_m.size() != static_cast<std::size_t>(width) * height || near_C.isEmpty()) return {};
  constexpr double kMaxCells = 4e6;
  const Eigen::Vector3d extent = near_C.sizes();
  const double cell = std::max(options.voxel_m, std::cbrt(extent.prod() / kMaxCells));
  const Eigen::Vector3i dims = (extent / cell).array().ceil().cast<int>().max(1).matrix();
  const std::size_t nx = dims.x(), ny = dims.y();
  std::vector<std::uint8_t> solid(nx * ny * dims.z(), 0);
  const int stride = options.pixel_stride;
  for (int k = 0; k < dims.z(); ++k)
    for (int j = 0; j < dims.y(); ++j)
      for (int i = 0; i < dims.x(); ++i) {
        const Eigen::Vector3d c =
            near_C.min() + (Eigen::Vector3d(i, j, k).array() + 0.5).matrix() * cell;
        std::size_t pixel = 0;
        if (!StridedPixel(intrinsics, stride, c, &pixel) || pixel >= farthest_m.size()) continue;
        const float f = farthest_m[pixel];
        if (!std::isfinite(f)) continue;
        const double boundary =
            f + options.unseen_margin_m + options.unseen_margin_per_m2 * double(f) * f;
        solid[i + nx * (j + ny * static_cast<std::size_t>(k))] =
            c.z() > boundary && c.z() <= boundary + options.unseen_depth_m;
      }
  return world::SignedDistanceGrid::FromOccupancy(near_C.min(), cell, dims, solid);
}

world::TriangleMesh UnseenSpaceBoundary(const common::CameraIntrinsics& intrinsics,
                                        const Eigen::Isometry3d& X_WC, int width, int height,
                                        const std::vector<float>& farthest_m,
                                        const Eigen::AlignedBox3d& near_C,
                                        const ShapeOptions& options) {
  world::TriangleMesh mesh;
  if (farthest_m.size() != static_cast<std::size_t>(width) * height || near_C.isEmpty())
    return mesh;
  // The strided pixels whose rays pass through the box: the rectangle its corners project to
  // (the whole image where a corner lies behind the camera).
  int u_min = 0, v_min = 0, u_max = width - 1, v_max = height - 1;
  bool all_in_front = true;
  Eigen::AlignedBox2d image_box;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d p_C = near_C.corner(static_cast<Eigen::AlignedBox3d::CornerType>(corner));
    if (p_C.z() <= intrinsics.near) {
      all_in_front = false;
      break;
    }
    image_box.extend(intrinsics.Project(p_C) / options.pixel_stride);
  }
  if (all_in_front) {
    u_min = std::max(u_min, static_cast<int>(std::floor(image_box.min().x())));
    v_min = std::max(v_min, static_cast<int>(std::floor(image_box.min().y())));
    u_max = std::min(u_max, static_cast<int>(std::ceil(image_box.max().x())));
    v_max = std::min(v_max, static_cast<int>(std::ceil(image_box.max().y())));
  }
  if (u_min > u_max || v_min > v_max) return mesh;
  const int step = options.unseen_grid_step;
  const int columns = (u_max - u_min) / step + 1, rows = (v_max - v_min) / step + 1;
  std::vector<int> vertex(static_cast<std::size_t>(columns) * rows, -1);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < columns; ++c) {
      const int su = u_min + c * step, sv = v_min + r * step;
      const float z = farthest_m[static_cast<std::size_t>(sv) * width + su];
      if (!std::isfinite(z)) continue;
      // Where the pixel's ray leaves the box (as a depth): what it saw beyond is far from any
      // grasp, and a boundary held inside the box keeps its walls short for the contact tree.
      const Eigen::Vector3d ray =
          BackProject(intrinsics, su * options.pixel_stride, sv * options.pixel_stride, 1.0);
      double enter = 0.0, leave = 0.0;
      RayThroughBox(Eigen::Vector3d::Zero(), ray, near_C, &enter, &leave);
      if (!(leave > enter)) continue;  // The ray misses the box.
      const double pushed =
          std::min(leave, z + options.unseen_margin_m + options.unseen_margin_per_m2 * z * z);
      vertex[static_cast<std::size_t>(r) * columns + c] = static_cast<int>(mesh.vertices.size());
      mesh.vertices.push_back(X_WC * BackProject(intrinsics, su * options.pixel_stride,
                                                 sv * options.pixel_stride, pushed));
    }
  }
  // Two triangles per grid square, wound to face the camera (u to the right, v down, z ahead):
  // kept across depth jumps, where they wall off what the nearer surface hid.
  auto at = [&](int r, int c) { return vertex[static_cast<std::size_t>(r) * columns + c]; };
  for (int r = 0; r + 1 < rows; ++r) {
    for (int c = 0; c + 1 < columns; ++c) {
      const int a = at(r, c), b = at(r, c + 1), d = at(r + 1, c), e = at(r + 1, c + 1);
      if (a >= 0 && d >= 0 && b >= 0) mesh.triangles.emplace_back(a, d, b);
      if (b >= 0 && d >= 0 && e >= 0) mesh.triangles.emplace_back(b, d, e);
    }
  }
  // Vertices of no triangle (isolated readings) are dropped.
  std::vector<int> used(mesh.vertices.size(), -1);
  world::TriangleMesh compact;
  for (Eigen::Vector3i& triangle : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      int& index = used[triangle[k]];
      if (index < 0) {
        index = static_cast<int>(compact.vertices.size());
        compact.vertices.push_back(mesh.vertices[triangle[k]]);
      }
      triangle[k] = index;
    }
  compact.triangles = std::move(mesh.triangles);
  return compact;
}

std::vector<Eigen::Vector3d> ShapeReconstructor::StaticPoints_C() const {
  std::vector<Eigen::Vector3d> points;
  const int stride = options_.pixel_stride;
  for (int v = 0; v < reference_.height; v += stride) {
    for (int u = 0; u < reference_.width; u += stride) {
      const std::size_t pixel = static_cast<std::size_t>(v) * reference_.width + u;
      const float z = reference_.depth_m[pixel];
      const float z_latest = latest_.depth_m[pixel];
      if (!std::isfinite(z) || !std::isfinite(z_latest) || Ignored(reference_ignore_, pixel) ||
          Ignored(latest_ignore_, pixel) || std::abs(z - z_latest) >= options_.change_threshold_m)
        continue;
      points.push_back(BackProject(intrinsics_, u, v, z));
    }
  }
  return points;
}

std::vector<Eigen::Vector3d> ShapeReconstructor::RestPoints_B(
    const BodyCloud& cloud, const Eigen::Isometry3d& X_CB_rest,
    const std::vector<Eigen::Vector3d>& kept_B) const {
  std::vector<Eigen::Vector3d> points;
  if (!has_reference_ || kept_B.empty()) return points;
  // Near the kept points: within the 27 coarse cells around one of them.
  constexpr double kNear = 0.03;
  std::set<std::int64_t> occupied;
  for (const Eigen::Vector3d& p : kept_B) {
    const Eigen::Matrix<std::int64_t, 3, 1> c = CellOf(p, kNear);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz)
          occupied.insert(PackCell(c + Eigen::Matrix<std::int64_t, 3, 1>(dx, dy, dz)));
  }
  const int stride = options_.pixel_stride;
  const double tau = options_.change_threshold_m;
  const Eigen::Isometry3d X_BC_rest = X_CB_rest.inverse();
  for (int v = 0; v < reference_.height; v += stride) {
    for (int u = 0; u < reference_.width; u += stride) {
      const std::size_t pixel = static_cast<std::size_t>(v) * reference_.width + u;
      const float z = reference_.depth_m[pixel];
      if (!std::isfinite(z) || Ignored(reference_ignore_, pixel)) continue;
      // What stayed in place by the latest frame is not the part (it has moved away).
      const float z_latest = latest_.depth_m[pixel];
      if (std::isfinite(z_latest) && !Ignored(latest_ignore_, pixel) &&
          std::abs(z_latest - z) < tau)
        continue;
      const Eigen::Vector3d p_B = X_BC_rest * BackProject(intrinsics_, u, v, z);
      if (!occupied.count(PackCell(CellOf(p_B, kNear)))) continue;
      // Judged by the keyframes: none may see through where the part carried the point; and
      // where one sees it there, one must also show it gone from where it was (a surface that
      // the motion maps onto itself, as the floor under a turning door, proves nothing).
      // A point hidden at every keyframe (behind the hand) is kept.
      const std::size_t reference_strided =
          static_cast<std::size_t>(v / stride) * strided_width_ + u / stride;
      bool seen_through = false, seen_carried = false, seen_moved = false;
      for (const BodyView& keyframe : cloud.keyframe_depths) {
        const Eigen::Vector3d p_C = keyframe.X_CB * p_B;
        std::size_t carried = 0;
        if (!StridedIndex(p_C, &carried)) continue;
        const float seen = keyframe.depth_m[carried];
        if (!std::isfinite(seen)) continue;
        if (seen > p_C.z() + tau) {
          seen_through = true;
          break;
        }
        if (std::abs(seen - p_C.z()) < tau) {
          seen_carried = true;
          const float there_before = keyframe.depth_m[reference_strided];
          if (std::isfinite(there_before) && std::abs(there_before - z) >= tau) seen_moved = true;
        }
      }
      if (!seen_through && (!seen_carried || seen_moved)) points.push_back(p_B);
    }
  }
  return points;
}

std::optional<Eigen::Isometry3d> ShapeReconstructor::RestPose(
    const BodyCloud& cloud, const Eigen::Isometry3d& X_CB, const common::JointModel* joint,
    const std::vector<Eigen::Vector3d>& kept_B) const {
  if (joint == nullptr)
    return cloud.has_rest_pose ? std::optional<Eigen::Isometry3d>(cloud.X_CB_rest) : std::nullopt;
  const common::JointModel& model = *joint;
  const Eigen::Isometry3d X_WB = X_WC_ * X_CB;
  double dq = model.q;
  if (cloud.has_rest_pose) {
    // The rebuilt motion from rest to now, measured where the part's points are.
    Eigen::Vector3d centroid_B = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& p : kept_B) centroid_B += p;
    if (!kept_B.empty()) centroid_B /= static_cast<double>(kept_B.size());
    const Eigen::Isometry3d X_WB_rest = X_WC_ * cloud.X_CB_rest;
    const common::Pose motion_W = common::Pose::FromIsometry(X_WB * X_WB_rest.inverse());
    dq = common::JointDisplacement(model, motion_W, X_WB_rest * centroid_B);
  }
  return X_WC_.inverse() * common::JointMotion(model, -dq).ToIsometry() * X_WB;
}

std::vector<BodyShape> ShapeReconstructor::Reconstruct(
    const std::vector<RigidBodyEstimate>& bodies,
    const std::map<int, common::JointModel>& joint_of_body) const {
  const double max_edge = options_.max_edge_cells * options_.voxel_m;
  auto mesh_points = [&](std::vector<Eigen::Vector3d> points, std::vector<Eigen::Vector3d> views,
                         BodyShape* shape) {
    shape->num_points = static_cast<int>(points.size());
    if (shape->num_points < options_.min_points) {
      shape->note = "too few points for a mesh (" + std::to_string(shape->num_points) + " of " +
                    std::to_string(options_.min_points) + ")";
      return;
    }
    shape->mesh_W = ReconstructSurface(points, views, options_.smoothing_neighbors, max_edge);
    if (shape->mesh_W.triangles.empty()) {
      shape->mesh_W = {};
      shape->note = "the points span no surface";
    }
  };

  std::vector<BodyShape> shapes;
  BodyShape environment;
  environment.body = 0;
  std::vector<Eigen::Vector3d> moving_points_C;    // Where the moving parts are now.
  Eigen::AlignedBox3d rest_points_C;               // And where they were at rest.
  std::vector<world::TriangleMesh> rest_meshes_C;  // Their meshes placed where they rested.
  for (const RigidBodyEstimate& body : bodies) {
    if (body.id == 0) continue;
    BodyShape shape;
    shape.body = body.id;
    const auto cloud = clouds_.find(body.id);
    if (!options_.enabled) {
      shape.note = "shapes are not gathered (estimator.shapes.enabled is false)";
    } else if (cloud == clouds_.end()) {
      shape.note = "too few points for a mesh (0 of " + std::to_string(options_.min_points) + ")";
    } else {
      shape.num_keyframes = cloud->second.num_keyframes;
      const Eigen::Isometry3d X_WB = X_WC_ * body.X_CB;
      // The cells seen at enough keyframes, then the part's rest in the reference frame
      // averaged into cells of its own (seen once, they are judged by RestPoints_B instead).
      std::map<std::int64_t, Cell> cells;
      std::vector<Eigen::Vector3d> kept_B;
      const std::vector<BodyView>& views = cloud->second.keyframe_depths;
      const bool carve = options_.carve_views > 0;
      for (const auto& [key, cell] : cloud->second.cells) {
        if (cell.keyframes < options_.min_keyframes_per_cell) continue;
        if (carve && ViewsSeeingThrough(intrinsics_, options_, views, cell.sum / cell.count) >=
                         options_.carve_views)
          continue;
        cells[key] = cell;
        kept_B.push_back(cell.sum / cell.count);
      }
      const auto joint = joint_of_body.find(body.id);
      const std::optional<Eigen::Isometry3d> X_CB_rest =
          RestPose(cloud->second, body.X_CB,
                   joint == joint_of_body.end() ? nullptr : &joint->second, kept_B);
      if (X_CB_rest) {
        const Eigen::Vector3d p_BCo_rest = X_CB_rest->inverse().translation();
        for (const Eigen::Vector3d& p_B : RestPoints_B(cloud->second, *X_CB_rest, kept_B)) {
          Cell& cell = cells[CellKey(p_B)];
          cell.sum += p_B;
          cell.view_sum += p_BCo_rest;
          ++cell.count;
        }
      }
      std::vector<Eigen::Vector3d> points, view_points;
      for (const auto& [key, cell] : cells) {
        const Eigen::Vector3d p_B = cell.sum / cell.count;
        points.push_back(X_WB * p_B);
        view_points.push_back(X_WB * (cell.view_sum / cell.count));
        moving_points_C.push_back(body.X_CB * p_B);
        if (X_CB_rest) rest_points_C.extend(*X_CB_rest * p_B);
      }
      mesh_points(std::move(points), std::move(view_points), &shape);
      if (X_CB_rest && !shape.mesh_W.triangles.empty()) {
        world::TriangleMesh mesh_C_rest = shape.mesh_W;
        const Eigen::Isometry3d X_CrestW = *X_CB_rest * X_WB.inverse();
        for (Eigen::Vector3d& v : mesh_C_rest.vertices) v = X_CrestW * v;
        rest_meshes_C.push_back(std::move(mesh_C_rest));
      }
      if (!shape.mesh_W.triangles.empty() && carve) {
        world::TriangleMesh mesh_B = shape.mesh_W;
        const Eigen::Isometry3d X_BW = X_WB.inverse();
        for (Eigen::Vector3d& v : mesh_B.vertices) v = X_BW * v;
        std::vector<BodyView> rest_view;
        if (X_CB_rest)
          rest_view.push_back({*X_CB_rest, StridedDepth(reference_, reference_ignore_), {}});
        // The grid in the frame S along the part's faces: the same keyframes, seen from S.
        Eigen::Isometry3d X_BS = Eigen::Isometry3d::Identity();
        X_BS.linear() = DominantFaceAxes(mesh_B);
        const Eigen::Isometry3d X_SB = X_BS.inverse();
        for (Eigen::Vector3d& v : mesh_B.vertices) v = X_SB * v;
        std::vector<BodyView> views_S = views;
        for (BodyView& view : views_S) view.X_CB = view.X_CB * X_BS;
        for (BodyView& view : rest_view) view.X_CB = view.X_CB * X_BS;
        SeenSolids solids =
            SeenSolidWithExtension(intrinsics_, options_, views_S, mesh_B, rest_view);
        shape.solid_S = std::make_shared<const world::SignedDistanceGrid>(std::move(solids.seen));
        if (solids.extended)
          shape.extended_solid_S =
              std::make_shared<const world::SignedDistanceGrid>(std::move(*solids.extended));
        shape.X_WS = X_WB * X_BS;
      }
    }
    shapes.push_back(std::move(shape));
  }

  if (!options_.enabled) {
    environment.note = "shapes are not gathered (estimator.shapes.enabled is false)";
  } else if (!has_reference_) {
    environment.note = "no frame seen";
  } else if (moving_points_C.empty()) {
    environment.note = "no moving part to mesh the environment around";
  } else {
    // Cells of the environment's points, kept where a moving part's point is within the margin.
    Eigen::AlignedBox3d near_parts;
    for (const Eigen::Vector3d& p : moving_points_C) near_parts.extend(p);
    near_parts.min().array() -= options_.environment_margin_m;
    near_parts.max().array() += options_.environment_margin_m;
    std::map<std::int64_t, Cell> cells;
    for (const Eigen::Vector3d& p_C : StaticPoints_C()) {
      if (!near_parts.contains(p_C)) continue;
      Cell& cell = cells[CellKey(p_C)];
      cell.sum += p_C;
      ++cell.count;
    }
    std::vector<Eigen::Vector3d> points, views;
    const Eigen::Vector3d p_WCo = X_WC_.translation();
    for (const auto& [key, cell] : cells) {
      points.push_back(X_WC_ * (cell.sum / cell.count));
      views.push_back(p_WCo);
    }
    environment.num_keyframes = 1;
    mesh_points(std::move(points), std::move(views), &environment);
    if (options_.unseen_space) {
      // Where a hand may go: around the parts as they are now and as they were at rest.
      Eigen::AlignedBox3d near_rest = rest_points_C;
      if (!near_rest.isEmpty()) {
        near_rest.min().array() -= options_.environment_margin_m;
        near_rest.max().array() += options_.environment_margin_m;
      }
      // What a moving part swept on its way from where it rested is not the environment's: a
      // pixel sees at least as far as the part at rest, where the first frame showed it there
      // or showed nothing (the robot in front).
      std::vector<float> farthest = farthest_seen_.farthest();
      const int stride = options_.pixel_stride;
      for (const world::TriangleMesh& mesh_C : rest_meshes_C) {
        const std::vector<float> rest =
            NearestSurfaceDepth(intrinsics_, stride, strided_width_, strided_height_, mesh_C);

        for (std::size_t i = 0; i < rest.size() && i < farthest.size(); ++i) {
          if (!std::isfinite(rest[i])) continue;
          const std::size_t pixel =
              static_cast<std::size_t>(i / strided_width_) * stride * reference_.width +
              (i % strided_width_) * stride;
          const float z = reference_.depth_m[pixel];
          const bool showed_it = std::isfinite(z) && std::abs(z - rest[i]) < ChangeThreshold(z);
          const bool showed_nothing = !(z > 0.0f) || Ignored(reference_ignore_, pixel);
          if ((showed_it || showed_nothing) && !(farthest[i] >= rest[i])) farthest[i] = rest[i];
        }
      }
      if (options_.unseen_fill_pixels > 0)
        farthest = FillNeverSeen(std::move(farthest), strided_width_, strided_height_,
                                 options_.unseen_fill_pixels);
      const Eigen::AlignedBox3d near_C = near_parts.merged(near_rest);
      environment.unseen_W = UnseenSpaceBoundary(intrinsics_, X_WC_, strided_width_,
                                                 strided_height_, farthest, near_C, options_);
      environment.unseen_solid_C =
          std::make_shared<const world::SignedDistanceGrid>(UnseenSpaceSolid(
              intrinsics_, strided_width_, strided_height_, farthest, near_C, options_));
      environment.X_WC = X_WC_;
      environment.unseen_depth_m = options_.unseen_depth_m;
    }
  }
  shapes.insert(shapes.begin(), std::move(environment));
  return shapes;
}

int ViewsSeeingThrough(const common::CameraIntrinsics& intrinsics, const ShapeOptions& options,
                       const std::vector<BodyView>& views, const Eigen::Vector3d& p_B) {
  int seeing_through = 0;
  for (const BodyView& view : views) {
    const Eigen::Vector3d p_C = view.X_CB * p_B;
    std::size_t index = 0;
    if (!StridedPixel(intrinsics, options.pixel_stride, p_C, &index) ||
        index >= view.depth_m.size())
      continue;
    const float seen = view.depth_m[index];
    const double z = p_C.z();
    if (std::isfinite(seen) &&
        seen > z + options.carve_margin_m + options.carve_margin_per_m2 * z * z)
      ++seeing_through;
  }
  return seeing_through;
}

Eigen::Matrix3d DominantFaceAxes(const world::TriangleMesh& mesh) {
  std::vector<Eigen::Vector3d> normals;
  std::vector<double> areas;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d n = (mesh.vertices[t[1]] - mesh.vertices[t[0]])
                                  .cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]);
    const double twice_area = n.norm();
    if (!(twice_area > 0.0)) continue;
    normals.push_back(n / twice_area);
    areas.push_back(0.5 * twice_area);
  }
  if (normals.empty()) return Eigen::Matrix3d::Identity();
  // The direction that the most area faces within kCone, either way, among the normals given
  // (tried as candidates in turn: each triangle's own normal, on a thinned set).
  const double kCone = std::cos(20.0 * M_PI / 180.0);
  const std::size_t stride = std::max<std::size_t>(1, normals.size() / 400);
  auto most_faced = [&](const auto& allowed) {
    double best_area = -1.0;
    Eigen::Vector3d best = Eigen::Vector3d::Zero();
    for (std::size_t c = 0; c < normals.size(); c += stride) {
      if (!allowed(normals[c])) continue;
      double area = 0.0;
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (std::size_t i = 0; i < normals.size(); ++i) {
        const double along = normals[i].dot(normals[c]);
        if (std::abs(along) < kCone) continue;
        area += areas[i];
        sum += (along < 0.0 ? -areas[i] : areas[i]) * normals[i];
      }
      if (area > best_area && sum.norm() > 0.0) {
        best_area = area;
        best = sum.normalized();
      }
    }
    return best;
  };
  Eigen::Matrix3d R;
  R.col(0) = most_faced([](const Eigen::Vector3d&) { return true; });
  Eigen::Vector3d second =
      most_faced([&](const Eigen::Vector3d& n) { return std::abs(n.dot(R.col(0))) < 0.3; });
  second -= second.dot(R.col(0)) * R.col(0);
  if (!(second.norm() > 1e-6)) {
    // One face only: any direction in it.
    second = R.col(0).unitOrthogonal();
  }
  R.col(1) = second.normalized();
  R.col(2) = R.col(0).cross(R.col(1));
  // Refined: the rotation that best maps each axis onto the normals near it (Procrustes).
  for (int iteration = 0; iteration < 3; ++iteration) {
    Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
    for (std::size_t i = 0; i < normals.size(); ++i)
      for (int a = 0; a < 3; ++a) {
        const double along = normals[i].dot(R.col(a));
        if (std::abs(along) < kCone) continue;
        const Eigen::Vector3d axis = along < 0.0 ? Eigen::Vector3d(-R.col(a)) : R.col(a);
        M += areas[i] * normals[i] * (axis.transpose() * R);  // n against the axis in R's frame.
      }
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
    D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
    R = svd.matrixU() * D * svd.matrixV().transpose();
  }
  return R;
}

world::SignedDistanceGrid SeenSolid(const common::CameraIntrinsics& intrinsics,
                                    const ShapeOptions& options, const std::vector<BodyView>& views,
                                    const world::TriangleMesh& mesh_B,
                                    const std::vector<BodyView>& extension_views) {
  SeenSolids solids = SeenSolidWithExtension(intrinsics, options, views, mesh_B, extension_views);
  return solids.extended ? std::move(*solids.extended) : std::move(solids.seen);
}

SeenSolids SeenSolidWithExtension(const common::CameraIntrinsics& intrinsics,
                                  const ShapeOptions& options, const std::vector<BodyView>& views,
                                  const world::TriangleMesh& mesh_B,
                                  const std::vector<BodyView>& extension_views) {
  if (mesh_B.triangles.empty()) return {};
  Eigen::AlignedBox3d bounds;
  for (const Eigen::Vector3d& v : mesh_B.vertices) bounds.extend(v);
  const double cell = options.voxel_m;
  const double depth = options.solid_depth_m;
  // The grid of the solid near the surface, and around it the room its extension may take.
  const Eigen::Vector3d near_origin = bounds.min() - Eigen::Vector3d::Constant(depth + 2.0 * cell);
  const Eigen::Vector3d near_extent =
      bounds.sizes() + Eigen::Vector3d::Constant(2.0 * depth + 4.0 * cell);
  const Eigen::Vector3i near_dims = (near_extent / cell).array().ceil().cast<int>().max(1).matrix();
  const int extension_steps = static_cast<int>(std::ceil(options.solid_extension_m / cell));
  const Eigen::Vector3d origin = near_origin - Eigen::Vector3d::Constant(extension_steps * cell);
  const Eigen::Vector3i dims = near_dims + Eigen::Vector3i::Constant(2 * extension_steps);
  const std::size_t nx = dims.x(), ny = dims.y();
  auto index_of = [&](const Eigen::Vector3i& c) {
    return c.x() + nx * (c.y() + ny * static_cast<std::size_t>(c.z()));
  };
  auto centre_of = [&](const Eigen::Vector3i& c) {
    return Eigen::Vector3d(origin + (c.cast<double>().array() + 0.5).matrix() * cell);
  };
  std::vector<std::uint8_t> solid(nx * ny * dims.z(), 0);
  // Only cells within the solid's depth of the surface can be solid: those around the cells that
  // points of the triangles, a cell apart, fall in.
  std::vector<std::uint8_t> near(solid.size(), 0);
  const int reach = static_cast<int>(std::ceil(depth / cell)) + 1;
  std::set<std::int64_t> surface_cells;
  std::vector<Eigen::Vector3i> seeds;
  for (const Eigen::Vector3i& t : mesh_B.triangles) {
    const Eigen::Vector3d& a = mesh_B.vertices[t[0]];
    const Eigen::Vector3d& b = mesh_B.vertices[t[1]];
    const Eigen::Vector3d& c = mesh_B.vertices[t[2]];
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    const int steps = std::max(1, static_cast<int>(std::ceil(longest / cell)));
    for (int i = 0; i <= steps; ++i)
      for (int j = 0; i + j <= steps; ++j) {
        const Eigen::Vector3d p = a + (double(i) / steps) * (b - a) + (double(j) / steps) * (c - a);
        const Eigen::Vector3i cell_of = ((p - origin) / cell).array().floor().cast<int>().matrix();
        if (surface_cells.insert(PackCell(cell_of.cast<std::int64_t>())).second)
          seeds.push_back(cell_of);
      }
  }
  for (const Eigen::Vector3i& c : seeds) {
    for (int dz = -reach; dz <= reach; ++dz)
      for (int dy = -reach; dy <= reach; ++dy)
        for (int dx = -reach; dx <= reach; ++dx) {
          const Eigen::Vector3i n = c + Eigen::Vector3i(dx, dy, dz);
          if ((n.array() < 0).any() || (n.array() >= dims.array()).any()) continue;
          near[index_of(n)] = 1;
        }
  }
  // The surface plane each solid cell lies behind (its nearest point and normal), which its
  // extension continues; and the cells that enough views saw through, which it never takes.
  struct Plane {
    Eigen::Vector3d point, normal;
  };
  std::vector<Plane> planes;
  std::vector<int> plane_of(solid.size(), -1);
  std::vector<std::uint8_t> seen_through(solid.size(), 0);
  const world::ContactMesh surface(mesh_B);
  for (int k = 0; k < dims.z(); ++k)
    for (int j = 0; j < dims.y(); ++j)
      for (int i = 0; i < dims.x(); ++i) {
        const std::size_t index = index_of({i, j, k});
        if (!near[index]) continue;
        const Eigen::Vector3d centre = centre_of({i, j, k});
        // Seen through first: it is the cheaper test, and it clears most of the space in front.
        if (ViewsSeeingThrough(intrinsics, options, views, centre) >= options.carve_views) {
          seen_through[index] = 1;
          continue;
        }
        Eigen::Vector3d closest, normal;
        surface.ClosestPoint(centre, &closest, &normal);
        const Eigen::Vector3d offset = centre - closest;
        solid[index] = offset.dot(normal) < 0.0 && offset.norm() <= depth;
        if (solid[index]) {
          plane_of[index] = static_cast<int>(planes.size());
          planes.push_back({closest, normal});
        }
      }
  // The extension: from the solid, cell by cell (in index order, so the same in every run), a
  // board goes on as deep as the solid behind its plane, up to solid_extension_m beyond, where
  // no view (the extension's own included) saw through and no seen surface lies behind it. A
  // part's border the camera never saw past (behind the arm) is no edge to hook a finger under.
  std::vector<std::uint8_t> seen_solid;
  bool extension_added = false;
  if (extension_steps > 0) {
    seen_solid = solid;
    std::vector<BodyView> all_views = views;
    all_views.insert(all_views.end(), extension_views.begin(), extension_views.end());
    std::vector<int> steps_of(solid.size(), -1);
    std::deque<std::size_t> frontier;
    for (std::size_t index = 0; index < solid.size(); ++index)
      if (solid[index]) {
        steps_of[index] = 0;
        frontier.push_back(index);
      }
    const std::array<Eigen::Vector3i, 6> neighbours = {
        Eigen::Vector3i(-1, 0, 0), Eigen::Vector3i(1, 0, 0),  Eigen::Vector3i(0, -1, 0),
        Eigen::Vector3i(0, 1, 0),  Eigen::Vector3i(0, 0, -1), Eigen::Vector3i(0, 0, 1)};
    while (!frontier.empty()) {
      const std::size_t index = frontier.front();
      frontier.pop_front();
      if (steps_of[index] >= extension_steps) continue;
      const Eigen::Vector3i c(static_cast<int>(index % nx), static_cast<int>((index / nx) % ny),
                              static_cast<int>(index / (nx * ny)));
      const Plane& plane = planes[plane_of[index]];
      for (const Eigen::Vector3i& step : neighbours) {
        const Eigen::Vector3i n = c + step;
        if ((n.array() < 0).any() || (n.array() >= dims.array()).any()) continue;
        const std::size_t next = index_of(n);
        if (steps_of[next] >= 0 || seen_through[next]) continue;
        const Eigen::Vector3d centre = centre_of(n);
        const double behind = (centre - plane.point).dot(plane.normal);
        if (!(behind < 0.0 && behind >= -depth)) continue;
        steps_of[next] = std::numeric_limits<int>::max();  // Judged: not again.
        if (ViewsSeeingThrough(intrinsics, options, all_views, centre) >= 1) continue;
        Eigen::Vector3d closest, normal;
        surface.ClosestPoint(centre, &closest, &normal);
        if ((centre - closest).dot(normal) > 0.0) continue;
        solid[next] = 1;
        extension_added = true;
        steps_of[next] = steps_of[index] + 1;
        plane_of[next] = plane_of[index];
        frontier.push_back(next);
      }
    }
  }
  // Each grid shrinks back to the near one where the extension took nothing beyond it.
  auto cropped_grid = [&](const std::vector<std::uint8_t>& occupancy) {
    Eigen::Vector3i lo = Eigen::Vector3i::Constant(extension_steps);
    Eigen::Vector3i hi = lo + near_dims;
    for (int k = 0; k < dims.z(); ++k)
      for (int j = 0; j < dims.y(); ++j)
        for (int i = 0; i < dims.x(); ++i)
          if (occupancy[index_of({i, j, k})]) {
            lo = lo.cwiseMin(Eigen::Vector3i(i, j, k) - Eigen::Vector3i::Constant(2));
            hi = hi.cwiseMax(Eigen::Vector3i(i, j, k) + Eigen::Vector3i::Constant(3));
          }
    lo = lo.cwiseMax(Eigen::Vector3i::Zero());
    hi = hi.cwiseMin(dims);
    const Eigen::Vector3i kept = hi - lo;
    std::vector<std::uint8_t> cropped(static_cast<std::size_t>(kept.x()) * kept.y() * kept.z(), 0);
    for (int k = 0; k < kept.z(); ++k)
      for (int j = 0; j < kept.y(); ++j)
        for (int i = 0; i < kept.x(); ++i)
          cropped[i + kept.x() * (j + static_cast<std::size_t>(kept.y()) * k)] =
              occupancy[index_of(lo + Eigen::Vector3i(i, j, k))];
    return world::SignedDistanceGrid::FromOccupancy(origin + lo.cast<double>() * cell, cell, kept,
                                                    cropped);
  };
  if (!extension_added) return {cropped_grid(solid), std::nullopt};
  return {cropped_grid(seen_solid), cropped_grid(solid)};
}

world::TriangleMesh ReconstructSurface(const std::vector<Eigen::Vector3d>& points,
                                       const std::vector<Eigen::Vector3d>& view_points,
                                       int smoothing_neighbors, double max_edge_m) {
  if (points.size() != view_points.size())
    throw std::invalid_argument("ReconstructSurface: one view point per point is needed");
  world::TriangleMesh mesh;
  if (points.size() < 4) return mesh;
  std::vector<CgalPoint> cgal_points;
  cgal_points.reserve(points.size());
  for (const Eigen::Vector3d& p : points) cgal_points.emplace_back(p.x(), p.y(), p.z());
  if (smoothing_neighbors > 0 && static_cast<int>(points.size()) > smoothing_neighbors)
    CGAL::jet_smooth_point_set<CGAL::Sequential_tag>(
        cgal_points, static_cast<unsigned int>(smoothing_neighbors));
  // The surface is made of the triangles of the alpha complex at an alpha of half the longest
  // edge, squared: the dangling ones (no solid tetrahedron on either side), and of the boundary
  // of its solid parts (where the noisy sheet of points is thick enough for flat tetrahedra) the
  // side that faces where the points were seen from, so that a sheet gives one layer. The
  // complex is classified here from the Delaunay tetrahedralization (unique for points in
  // general position, and CGAL builds it in a fixed order) by geometry alone; CGAL's
  // Alpha_shape_3 and its advancing front order ties by memory address, and gave a few other
  // triangles in every process. Sorted, the output is the same in every process.
  std::vector<std::pair<CgalPoint, std::size_t>> indexed;
  indexed.reserve(cgal_points.size());
  for (std::size_t i = 0; i < cgal_points.size(); ++i) indexed.emplace_back(cgal_points[i], i);
  const Delaunay delaunay(indexed.begin(), indexed.end());
  if (delaunay.dimension() < 3) return mesh;  // Coplanar points: no tetrahedra to classify.
  const double alpha = 0.25 * max_edge_m * max_edge_m;
  // Every construction takes its points in the order of their indices: the rounding of a
  // circumsphere depends on the order of its points, and a facet comes from either of its cells.
  auto solid = [&](const Delaunay::Cell_handle& cell) {
    if (delaunay.is_infinite(cell)) return false;
    std::array<std::size_t, 4> v;
    for (int k = 0; k < 4; ++k) v[k] = cell->vertex(k)->info();
    std::sort(v.begin(), v.end());
    return CGAL::squared_radius(cgal_points[v[0]], cgal_points[v[1]], cgal_points[v[2]],
                                cgal_points[v[3]]) <= alpha;
  };
  std::vector<std::array<std::size_t, 3>> facets;
  for (auto f = delaunay.finite_facets_begin(); f != delaunay.finite_facets_end(); ++f) {
    const Delaunay::Cell_handle cell = f->first;
    const int opposite = f->second;
    const Delaunay::Cell_handle neighbour = cell->neighbor(opposite);
    const bool cell_solid = solid(cell), neighbour_solid = solid(neighbour);
    if (cell_solid && neighbour_solid) continue;  // Buried inside a solid part.
    std::array<std::size_t, 3> facet;
    for (int k = 0; k < 3; ++k) facet[k] = cell->vertex((opposite + 1 + k) % 4)->info();
    std::sort(facet.begin(), facet.end());
    const std::array<CgalPoint, 3> corner{cgal_points[facet[0]], cgal_points[facet[1]],
                                          cgal_points[facet[2]]};
    if (!cell_solid && !neighbour_solid) {
      // Dangling: its own smallest sphere is within alpha and holds neither apex.
      if (CGAL::squared_radius(corner[0], corner[1], corner[2]) > alpha) continue;
      const CgalPoint centre = CGAL::circumcenter(corner[0], corner[1], corner[2]);
      const double radius2 = CGAL::squared_distance(centre, corner[0]);
      bool attached = false;
      for (const Delaunay::Cell_handle& side : {cell, neighbour}) {
        if (delaunay.is_infinite(side)) continue;
        const int apex = side == cell ? opposite : side->index(cell);
        if (CGAL::squared_distance(side->vertex(apex)->point(), centre) < radius2) attached = true;
      }
      if (attached) continue;
    } else {
      // On a solid part's boundary: keep the side that faces the viewer. The normal comes
      // from the sorted corners and its side from the exact orientation of `cell`'s apex, so
      // that both cells of the facet decide alike.
      const Eigen::Vector3d c0(corner[0].x(), corner[0].y(), corner[0].z());
      const Eigen::Vector3d c1(corner[1].x(), corner[1].y(), corner[1].z());
      const Eigen::Vector3d c2(corner[2].x(), corner[2].y(), corner[2].z());
      Eigen::Vector3d towards_cell = (c1 - c0).cross(c2 - c0);
      // A flat cell (its apex in the facet's plane) says nothing: ask the other side.
      // An infinite cell has no apex to go by either.
      CGAL::Orientation side =
          delaunay.is_infinite(cell)
              ? CGAL::ZERO
              : CGAL::orientation(corner[0], corner[1], corner[2], cell->vertex(opposite)->point());
      if (side == CGAL::ZERO && !delaunay.is_infinite(neighbour))
        side = -CGAL::orientation(corner[0], corner[1], corner[2],
                                  neighbour->vertex(neighbour->index(cell))->point());
      if (side == CGAL::ZERO) continue;
      if (side == CGAL::NEGATIVE) towards_cell = -towards_cell;
      const Eigen::Vector3d view =
          (view_points[facet[0]] + view_points[facet[1]] + view_points[facet[2]]) / 3.0;
      // `cell` lies towards the viewer: keep when `cell` is the empty side.
      if ((towards_cell.dot(view - (c0 + c1 + c2) / 3.0) > 0.0) == cell_solid) continue;
    }
    facets.push_back(facet);
  }
  std::sort(facets.begin(), facets.end());
  mesh.vertices.reserve(cgal_points.size());
  for (const CgalPoint& p : cgal_points) mesh.vertices.emplace_back(p.x(), p.y(), p.z());
  for (const std::array<std::size_t, 3>& f : facets) {
    const Eigen::Vector3d& a = mesh.vertices[f[0]];
    const Eigen::Vector3d& b = mesh.vertices[f[1]];
    const Eigen::Vector3d& c = mesh.vertices[f[2]];
    if ((b - a).norm() > max_edge_m || (c - b).norm() > max_edge_m || (a - c).norm() > max_edge_m)
      continue;
    const Eigen::Vector3d view = (view_points[f[0]] + view_points[f[1]] + view_points[f[2]]) / 3.0;
    const Eigen::Vector3d normal = (b - a).cross(c - a);
    Eigen::Vector3i triangle(static_cast<int>(f[0]), static_cast<int>(f[1]),
                             static_cast<int>(f[2]));
    if (normal.dot(view - (a + b + c) / 3.0) < 0.0) std::swap(triangle[1], triangle[2]);
    mesh.triangles.push_back(triangle);
  }
  // Only vertices that a triangle uses.
  std::vector<int> new_index(mesh.vertices.size(), -1);
  std::vector<Eigen::Vector3d> used;
  for (Eigen::Vector3i& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      int& index = new_index[t[k]];
      if (index < 0) {
        index = static_cast<int>(used.size());
        used.push_back(mesh.vertices[t[k]]);
      }
      t[k] = index;
    }
  }
  mesh.vertices = std::move(used);
  return mesh;
}

}  // namespace ipsim::estimator
