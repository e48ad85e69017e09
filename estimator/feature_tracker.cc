#include "estimator/feature_tracker.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Eigenvalues>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace ipsim::estimator {

namespace {

void Require(bool condition, const std::string& what) {
  if (!condition) throw std::invalid_argument("FeatureTracker: " + what);
}

/// Occupancy of the image by features on a grid of cells of the minimum feature distance, so
/// that "is there a feature within d" looks at 9 cells instead of every feature.
class FeatureGrid {
 public:
  FeatureGrid(int width, int height, double cell_px)
      : cell_(std::max(1.0, cell_px)),
        cols_(static_cast<int>(std::ceil(width / cell_)) + 1),
        rows_(static_cast<int>(std::ceil(height / cell_)) + 1),
        cells_(static_cast<size_t>(cols_) * rows_) {}

  bool HasNeighbourWithin(const Eigen::Vector2f& p, double distance) const {
    const int cx = CellX(p), cy = CellY(p);
    const int reach = static_cast<int>(std::ceil(distance / cell_));
    const double d2 = distance * distance;
    for (int y = std::max(0, cy - reach); y <= std::min(rows_ - 1, cy + reach); ++y)
      for (int x = std::max(0, cx - reach); x <= std::min(cols_ - 1, cx + reach); ++x)
        for (const Eigen::Vector2f& q : cells_[static_cast<size_t>(y) * cols_ + x])
          if ((q - p).cast<double>().squaredNorm() < d2) return true;
    return false;
  }

  void Add(const Eigen::Vector2f& p) {
    cells_[static_cast<size_t>(CellY(p)) * cols_ + CellX(p)].push_back(p);
  }

 private:
  int CellX(const Eigen::Vector2f& p) const {
    return std::clamp(static_cast<int>(p.x() / cell_), 0, cols_ - 1);
  }
  int CellY(const Eigen::Vector2f& p) const {
    return std::clamp(static_cast<int>(p.y() / cell_), 0, rows_ - 1);
  }

  double cell_;
  int cols_, rows_;
  std::vector<std::vector<Eigen::Vector2f>> cells_;
};

}  // namespace

class FeatureTracker::Impl {
 public:
  Impl(common::CameraIntrinsics camera, FeatureTrackerOptions options)
      : camera_(camera), options_(options) {
    Require(camera.width > 0 && camera.height > 0, "camera size must be positive");
    Require(camera.fx > 0 && camera.fy > 0, "focal lengths must be positive");
    Require(options.max_features >= 1, "max_features must be at least 1");
    Require(options.lk_window_px >= 3 && options.lk_window_px % 2 == 1,
            "lk_window_px must be odd and at least 3");
    Require(options.block_size >= 3 && options.block_size % 2 == 1,
            "block_size must be odd and at least 3");
    Require(options.pyramid_levels >= 0, "pyramid_levels must not be negative");
    Require(options.lk_max_iterations >= 1, "lk_max_iterations must be at least 1");
    Require(options.depth_window_radius_px >= 0 && options.depth_window_radius_px <= 7,
            "depth_window_radius_px must be in [0, 7]");
    Require(options.quality_level > 0 && options.quality_level < 1,
            "quality_level must be in (0, 1)");
    Require(options.bucket_columns >= 1 && options.bucket_rows >= 1 &&
                options.bucket_capacity_factor > 0,
            "detection buckets must be at least 1 x 1 with a positive capacity");
    Require(options.min_distance_px >= 0 && options.forward_backward_threshold_px > 0 &&
                options.min_corner_eigenvalue >= 0 && options.lk_min_eigenvalue >= 0 &&
                options.border_px >= 0 && options.depth_consistency_m > 0 &&
                options.lk_epsilon_px > 0,
            "thresholds must be positive");
    Require(options.reference_width_px >= 0, "reference_width_px must not be negative");
    if (options.reference_width_px > 0) {
      const double scale = static_cast<double>(camera.width) / options.reference_width_px;
      const auto odd = [scale](int size, int smallest) {
        const int scaled = static_cast<int>(std::lround(size * scale));
        return std::max(smallest, scaled % 2 == 1 ? scaled : scaled + 1);
      };
      options_.min_distance_px = options.min_distance_px * std::sqrt(scale);
      options_.block_size = odd(options.block_size, 3);
      options_.lk_window_px = odd(options.lk_window_px, 5);
      if (options.normal_window_radius_px > 0)
        options_.normal_window_radius_px =
            std::max(2, static_cast<int>(std::lround(options.normal_window_radius_px * scale)));
    }
    // See the class comment: one OpenCV thread keeps the results bit-identical between runs.
    cv::setNumThreads(1);
  }

  const std::vector<TrackedFeature>& Track(const common::RgbdFrame& frame,
                                           const std::vector<std::uint8_t>* ignore) {
    Require(frame.width == camera_.width && frame.height == camera_.height,
            "frame size differs from the camera's");
    const size_t pixels = static_cast<size_t>(frame.width) * frame.height;
    Require(frame.rgb.size() == 3 * pixels && frame.depth_m.size() == pixels,
            "frame without pixels");
    Require(ignore == nullptr || ignore->size() == pixels, "ignore mask of the wrong size");
    const cv::Mat rgb(frame.height, frame.width, CV_8UC3,
                      const_cast<std::uint8_t*>(frame.rgb.data()));
    cv::cvtColor(rgb, grey_, cv::COLOR_RGB2GRAY);
    const cv::Size window(options_.lk_window_px, options_.lk_window_px);
    std::vector<cv::Mat> pyramid;
    cv::buildOpticalFlowPyramid(grey_, pyramid, window, options_.pyramid_levels, true);

    if (!features_.empty() && !previous_pyramid_.empty()) TrackInto(pyramid);
    previous_pyramid_ = std::move(pyramid);
    ignore_ = ignore == nullptr ? nullptr : ignore->data();
    if (ignore_ != nullptr)
      std::erase_if(features_, [&](const TrackedFeature& f) { return Ignored(f.pixel); });

    eigen_ready_ = false;
    if (features_.empty() ||
        static_cast<double>(features_.size()) < options_.redetect_fraction * options_.max_features)
      Detect(frame, options_.max_features - static_cast<int>(features_.size()), nullptr);
    if (options_.motion_features > 0) DetectWhereTheDepthChanged(frame);

    for (TrackedFeature& f : features_) Lift(frame, f);
    return features_;
  }

  const std::vector<TrackedFeature>& features() const { return features_; }
  const common::CameraIntrinsics& camera() const { return camera_; }

 private:
  void TrackInto(const std::vector<cv::Mat>& pyramid) {
    std::vector<cv::Point2f> previous, forward, backward;
    previous.reserve(features_.size());
    for (const TrackedFeature& f : features_) previous.emplace_back(f.pixel.x(), f.pixel.y());
    std::vector<uchar> status_forward, status_backward;
    std::vector<float> error;
    const cv::Size window(options_.lk_window_px, options_.lk_window_px);
    const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                    options_.lk_max_iterations, options_.lk_epsilon_px);
    cv::calcOpticalFlowPyrLK(previous_pyramid_, pyramid, previous, forward, status_forward, error,
                             window, options_.pyramid_levels, criteria, 0,
                             options_.lk_min_eigenvalue);
    // The backward pass starts from zero flow at the forward result, not at the original point:
    // seeded with the answer it would return to it whether or not the forward track was right.
    cv::calcOpticalFlowPyrLK(pyramid, previous_pyramid_, forward, backward, status_backward, error,
                             window, options_.pyramid_levels, criteria, 0,
                             options_.lk_min_eigenvalue);

    const double fb2 =
        options_.forward_backward_threshold_px * options_.forward_backward_threshold_px;
    const double b = options_.border_px;
    // Features that converged onto the same spot are duplicates: keep the older (earlier) one.
    FeatureGrid grid(camera_.width, camera_.height, options_.min_distance_px);
    const double duplicate_px = 0.5 * options_.min_distance_px;
    std::vector<TrackedFeature> kept;
    kept.reserve(features_.size());
    for (size_t i = 0; i < features_.size(); ++i) {
      if (!status_forward[i] || !status_backward[i]) continue;
      const cv::Point2f d = backward[i] - previous[i];
      if (static_cast<double>(d.x) * d.x + static_cast<double>(d.y) * d.y > fb2) continue;
      const cv::Point2f& p = forward[i];
      if (!(p.x >= b && p.y >= b && p.x <= camera_.width - 1 - b && p.y <= camera_.height - 1 - b))
        continue;
      const Eigen::Vector2f pixel(p.x, p.y);
      if (duplicate_px > 0 && grid.HasNeighbourWithin(pixel, duplicate_px)) continue;
      grid.Add(pixel);
      TrackedFeature f = features_[i];
      f.pixel = pixel;
      ++f.age;
      kept.push_back(f);
    }
    features_ = std::move(kept);
  }

  /// Keeps up to motion_features features on pixels whose depth has changed since the first
  /// frame (where both have depth), detecting new ones there without the buckets' caps.
  void DetectWhereTheDepthChanged(const common::RgbdFrame& frame) {
    if (reference_depth_.empty()) {
      reference_depth_ = frame.depth_m;
      next_reference_depth_ = frame.depth_m;
      next_reference_time_ = frame.time;
      return;
    }
    // Two references a period apart: the one compared with is always between one and two
    // periods old.
    if (options_.motion_reference_age_s > 0.0 &&
        frame.time - next_reference_time_ >= options_.motion_reference_age_s) {
      reference_depth_.swap(next_reference_depth_);
      next_reference_depth_ = frame.depth_m;
      next_reference_time_ = frame.time;
    }
    changed_.assign(frame.depth_m.size(), 0);
    bool any = false;
    const float threshold = static_cast<float>(options_.motion_depth_change_m);
    const float per_m2 = static_cast<float>(options_.motion_depth_change_per_m2);
    for (size_t i = 0; i < changed_.size(); ++i) {
      const float now = frame.depth_m[i], before = reference_depth_[i];
      const float z = std::max(now, before);
      if (now > 0.0f && before > 0.0f &&
          std::abs(now - before) > std::max(threshold, per_m2 * z * z)) {
        changed_[i] = 1;
        any = true;
      }
    }
    if (!any) return;
    int on_changed = 0;
    for (const TrackedFeature& f : features_)
      on_changed += InMask(changed_.data(), f.pixel) ? 1 : 0;
    // Never more than max_features + motion_features in all. Features detected where a part
    // moved before stay when it rests; to make room for those of a part moving now, the older
    // features farthest from where the depth changes (a far floor's, plentiful) give way, as
    // many as were detected beyond the cap.
    const int cap = options_.max_features + options_.motion_features;
    const size_t old_count = features_.size();
    Detect(frame, options_.motion_features - on_changed, &changed_);
    const int excess = static_cast<int>(features_.size()) - cap;
    if (excess <= 0) return;
    cv::Mat unchanged(camera_.height, camera_.width, CV_8U);
    for (size_t i = 0; i < changed_.size(); ++i) unchanged.data[i] = changed_[i] ? 0 : 255;
    cv::Mat distance;
    cv::distanceTransform(unchanged, distance, cv::DIST_L2, 3);
    std::vector<std::pair<float, size_t>> far;  // (distance, index) of the older features.
    for (size_t i = 0; i < old_count; ++i) {
      const Eigen::Vector2f& p = features_[i].pixel;
      const int u = std::clamp(static_cast<int>(std::lround(p.x())), 0, camera_.width - 1);
      const int v = std::clamp(static_cast<int>(std::lround(p.y())), 0, camera_.height - 1);
      far.emplace_back(distance.at<float>(v, u), i);
    }
    // Farthest first; ties by index (the features' order is deterministic).
    std::sort(far.begin(), far.end(), [](const auto& x, const auto& y) {
      return x.first != y.first ? x.first > y.first : x.second < y.second;
    });
    std::vector<bool> drop(features_.size(), false);
    for (int k = 0; k < excess && k < static_cast<int>(far.size()); ++k) drop[far[k].second] = true;
    std::vector<TrackedFeature> kept;
    kept.reserve(features_.size());
    for (size_t i = 0; i < features_.size(); ++i)
      if (!drop[i]) kept.push_back(features_[i]);
    features_ = std::move(kept);
  }

  /// Whether the pixel nearest `p` is set in `mask` (width * height).
  bool InMask(const std::uint8_t* mask, const Eigen::Vector2f& p) const {
    const int u = std::clamp(static_cast<int>(std::lround(p.x())), 0, camera_.width - 1);
    const int v = std::clamp(static_cast<int>(std::lround(p.y())), 0, camera_.height - 1);
    return mask[static_cast<size_t>(v) * camera_.width + u] != 0;
  }

  /// Detects up to `wanted` new corners: anywhere under the buckets' caps, or only inside
  /// `region` (nonzero pixels) without them.
  void Detect(const common::RgbdFrame& frame, int wanted, const std::vector<std::uint8_t>* region) {
    if (wanted <= 0) return;
    if (!eigen_ready_) {
      cv::cornerMinEigenVal(grey_, eigen_, options_.block_size, 3);
      // Local maxima of the response in 3x3 neighbourhoods (non-maximum suppression).
      cv::dilate(eigen_, dilated_, cv::Mat());
      eigen_ready_ = true;
    }
    const double max_eigen = StrongestResponse(frame, region);
    const double threshold =
        std::max(options_.quality_level * max_eigen, options_.min_corner_eigenvalue);
    if (!(max_eigen >= threshold) || max_eigen <= 0.0) return;

    struct Candidate {
      float response;
      int index;  // v * width + u: ties broken by position, so the order is total.
    };
    std::vector<Candidate> candidates;
    const int margin = static_cast<int>(std::ceil(options_.border_px)) + 1;
    for (int v = margin; v < grey_.rows - margin; ++v) {
      const float* e = eigen_.ptr<float>(v);
      const float* m = dilated_.ptr<float>(v);
      for (int u = margin; u < grey_.cols - margin; ++u)
        if (e[u] >= threshold && e[u] == m[u] &&
            (region == nullptr || (*region)[static_cast<size_t>(v) * grey_.cols + u] != 0))
          candidates.push_back({e[u], v * grey_.cols + u});
    }
    std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
      return a.response != b.response ? a.response > b.response : a.index < b.index;
    });

    FeatureGrid grid(camera_.width, camera_.height, options_.min_distance_px);
    const int columns = options_.bucket_columns, rows = options_.bucket_rows;
    const int capacity = static_cast<int>(
        std::ceil(options_.bucket_capacity_factor * options_.max_features / (columns * rows)));
    std::vector<int> bucket_count(static_cast<size_t>(columns * rows), 0);
    auto bucket = [&](const Eigen::Vector2f& p) {
      const int cu = std::clamp(static_cast<int>(p.x() * columns / camera_.width), 0, columns - 1);
      const int cv = std::clamp(static_cast<int>(p.y() * rows / camera_.height), 0, rows - 1);
      return static_cast<size_t>(cv * columns + cu);
    };
    for (const TrackedFeature& f : features_) {
      grid.Add(f.pixel);
      ++bucket_count[bucket(f.pixel)];
    }
    std::vector<cv::Point2f> corners;
    for (const Candidate& c : candidates) {
      if (static_cast<int>(corners.size()) >= wanted) break;
      const Eigen::Vector2f p(static_cast<float>(c.index % grey_.cols),
                              static_cast<float>(c.index / grey_.cols));
      if (region == nullptr && bucket_count[bucket(p)] >= capacity) continue;
      if (Ignored(p)) continue;
      if (grid.HasNeighbourWithin(p, options_.min_distance_px)) continue;
      if (options_.detect_only_with_depth) {
        TrackedFeature probe;
        probe.pixel = p;
        Lift(frame, probe);
        if (!probe.has_depth) continue;
      }
      grid.Add(p);
      ++bucket_count[bucket(p)];
      corners.emplace_back(p.x(), p.y());
    }
    if (corners.empty()) return;
    // Sub-pixel corner positions: integer detections would cost up to half a pixel of
    // reprojection error from the first frame on.
    cv::cornerSubPix(grey_, corners, cv::Size(2, 2), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 0.01));
    const double b = options_.border_px;
    for (const cv::Point2f& p : corners) {
      if (!(p.x >= b && p.y >= b && p.x <= camera_.width - 1 - b && p.y <= camera_.height - 1 - b))
        continue;
      TrackedFeature f;
      f.id = next_id_++;
      f.pixel = Eigen::Vector2f(p.x, p.y);
      f.age = 0;
      features_.push_back(f);
    }
  }

  /// The largest corner response where a corner may be taken: inside `region` if given, and
  /// only where the depth is valid if detections need depth. Judged against the whole image's,
  /// high-contrast prints on walls beyond the depth sensor's range set the bar, and a far wooden
  /// part's faint corners fell under it.
  double StrongestResponse(const common::RgbdFrame& frame,
                           const std::vector<std::uint8_t>* region) const {
    double strongest = 0.0;
    if (region == nullptr && !options_.detect_only_with_depth) {
      cv::minMaxLoc(eigen_, nullptr, &strongest);
      return strongest;
    }
    for (int v = 0; v < eigen_.rows; ++v) {
      const float* e = eigen_.ptr<float>(v);
      for (int u = 0; u < eigen_.cols; ++u) {
        const size_t i = static_cast<size_t>(v) * eigen_.cols + u;
        if (region != nullptr && (*region)[i] == 0) continue;
        if (options_.detect_only_with_depth &&
            !(std::isfinite(frame.depth_m[i]) && frame.depth_m[i] > 0.0f))
          continue;
        strongest = std::max(strongest, static_cast<double>(e[u]));
      }
    }
    return strongest;
  }

  // Whether the pixel nearest `p` is one the frame says to ignore.
  bool Ignored(const Eigen::Vector2f& p) const { return ignore_ != nullptr && InMask(ignore_, p); }

  void Lift(const common::RgbdFrame& frame, TrackedFeature& f) const {
    f.has_depth = false;
    f.p_CF.setZero();
    f.has_normal = false;
    f.n_CF.setZero();
    const int r = options_.depth_window_radius_px;
    const int u0 = static_cast<int>(std::lround(f.pixel.x()));
    const int v0 = static_cast<int>(std::lround(f.pixel.y()));
    struct Sample {
      float du, dv, z;  // Offset from the feature's sub-pixel place, and depth.
    };
    Sample samples[225];  // (2 r + 1)², r at most 7.
    float depths[225];
    int count = 0, total = 0;
    for (int v = std::max(0, v0 - r); v <= std::min(frame.height - 1, v0 + r); ++v)
      for (int u = std::max(0, u0 - r); u <= std::min(frame.width - 1, u0 + r); ++u) {
        ++total;
        const float z = frame.depth_m[static_cast<size_t>(v) * frame.width + u];
        if (!(std::isfinite(z) && z > 0.0f)) continue;
        samples[count] = {static_cast<float>(u) - f.pixel.x(), static_cast<float>(v) - f.pixel.y(),
                          z};
        depths[count++] = z;
      }
    if (count == 0 || count < options_.depth_min_valid_fraction * total) return;
    std::nth_element(depths, depths + count / 2, depths + count);
    double z = depths[count / 2];
    const auto consistent_with = [&](const auto& depth_at) {
      int consistent = 0;
      for (int i = 0; i < count; ++i)
        consistent += std::abs(samples[i].z - depth_at(samples[i])) <= options_.depth_consistency_m;
      return consistent;
    };
    const int consistent = consistent_with([z](const Sample&) { return z; });
    const double enough = options_.depth_min_consistent_fraction * count;
    if (options_.depth_from_plane) {
      // z = a + b du + c dv, fitted to the depths consistent with the median (the surface most
      // of the window shows), then to those consistent with that plane.
      Eigen::Vector3d plane(z, 0.0, 0.0);
      bool fitted = false;
      for (int pass = 0; pass < 2; ++pass) {
        Eigen::Matrix3d normal_matrix = Eigen::Matrix3d::Zero();
        Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
        int used = 0;
        for (int i = 0; i < count; ++i) {
          const Eigen::Vector3d x(1.0, samples[i].du, samples[i].dv);
          if (std::abs(samples[i].z - plane.dot(x)) > options_.depth_consistency_m) continue;
          normal_matrix += x * x.transpose();
          rhs += x * static_cast<double>(samples[i].z);
          ++used;
        }
        const Eigen::LDLT<Eigen::Matrix3d> solver(normal_matrix);
        // A row or a column of depths alone does not fix a plane.
        if (used < 6 || solver.info() != Eigen::Success || !(solver.rcond() > 1e-6)) break;
        plane = solver.solve(rhs);
        fitted = true;
      }
      if (!fitted) {
        if (consistent < enough) return;
      } else {
        const int on_plane = consistent_with(
            [&plane](const Sample& s) { return plane.dot(Eigen::Vector3d(1.0, s.du, s.dv)); });
        if (on_plane < enough || !(plane.x() > 0.0)) return;
        // The depth's change per pixel against a pixel's footprint at that depth: the tangent
        // of the slant.
        const double footprint = plane.x() / std::sqrt(camera_.fx * camera_.fy);
        if (plane.tail<2>().norm() > std::tan(options_.depth_plane_max_slant_rad) * footprint)
          return;
        z = plane.x();
      }
    } else if (consistent < enough) {
      return;
    }
    f.p_CF = Eigen::Vector3d((f.pixel.x() - camera_.cx) / camera_.fx * z,
                             (f.pixel.y() - camera_.cy) / camera_.fy * z, z);
    f.has_depth = true;
    FitNormal(frame, u0, v0, z, f);
  }

  /// The normal of the plane through the depth around pixel (u0, v0) that lies within
  /// depth_consistency_m of the feature's depth z (the part it is on, not what lies behind an
  /// edge), if that patch is large and flat enough.
  void FitNormal(const common::RgbdFrame& frame, int u0, int v0, double z,
                 TrackedFeature& f) const {
    f.has_normal = false;
    f.n_CF.setZero();
    f.normal_sigma = 0.0;
    const int r = options_.normal_window_radius_px;
    if (r <= 0) return;
    std::vector<Eigen::Vector3d>& points = normal_points_;
    points.clear();
    int total = 0;
    for (int v = v0 - r; v <= v0 + r; ++v)
      for (int u = u0 - r; u <= u0 + r; ++u) {
        ++total;
        if (u < 0 || v < 0 || u >= frame.width || v >= frame.height) continue;
        const float d = frame.depth_m[static_cast<size_t>(v) * frame.width + u];
        if (!(std::isfinite(d) && d > 0.0f) || std::abs(d - z) > options_.depth_consistency_m)
          continue;
        points.emplace_back((u - camera_.cx) / camera_.fx * d, (v - camera_.cy) / camera_.fy * d,
                            d);
      }
    if (points.size() < 6 || points.size() < options_.depth_min_consistent_fraction * total) return;
    // A plane through the patch, then again through the points within 2.5 of its thickness: the
    // other face of an edge that the depth window let in (a drawer front's side) is left out.
    Eigen::Vector3d n = Eigen::Vector3d::Zero(), mean = Eigen::Vector3d::Zero();
    Eigen::Vector3d spread = Eigen::Vector3d::Zero();
    std::size_t count = points.size();
    for (int pass = 0; pass < 2; ++pass) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
      count = 0;
      for (const Eigen::Vector3d& p : points) {
        if (pass > 0 && std::abs((p - mean).dot(n)) > 2.5 * spread(0)) continue;
        sum += p;
        outer += p * p.transpose();
        ++count;
      }
      if (count < 6) return;
      mean = sum / static_cast<double>(count);
      const Eigen::Matrix3d scatter = outer / static_cast<double>(count) - mean * mean.transpose();
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
      if (eigen.info() != Eigen::Success) return;
      // Eigenvalues ascending: thickness along the normal, then the patch's two extents.
      spread = eigen.eigenvalues().cwiseMax(0.0).cwiseSqrt();
      n = eigen.eigenvectors().col(0).normalized();
      if (!(spread(1) > 0.0)) return;
    }
    if (count < options_.depth_min_consistent_fraction * total ||
        spread(0) > options_.normal_max_flatness * spread(1))
      return;
    if (n.dot(f.p_CF) > 0.0) n = -n;
    f.n_CF = n;
    // A structured-light camera's depth errors are shared by neighbouring pixels (its disparity
    // is matched over windows): about a 3 x 3 block counts as one sample.
    constexpr double kPixelsPerIndependentSample = 9.0;
    f.normal_sigma = std::max(options_.normal_min_sigma_rad,
                              spread(0) / (spread(1) * std::sqrt(static_cast<double>(count) /
                                                                 kPixelsPerIndependentSample)));
    f.has_normal = n.allFinite();
  }

  common::CameraIntrinsics camera_;
  FeatureTrackerOptions options_;
  std::vector<TrackedFeature> features_;
  std::vector<cv::Mat> previous_pyramid_;
  cv::Mat grey_, eigen_, dilated_;
  bool eigen_ready_ = false;                 // eigen_ and dilated_ are the current frame's.
  std::vector<float> reference_depth_;       // The depth that changes are taken against.
  std::vector<float> next_reference_depth_;  // The next reference, and when it was seen.
  double next_reference_time_ = 0.0;
  std::vector<std::uint8_t> changed_;                   // Pixels whose depth has changed since.
  const std::uint8_t* ignore_ = nullptr;                // The current frame's, during Track().
  mutable std::vector<Eigen::Vector3d> normal_points_;  // FitNormal's scratch space.
  int next_id_ = 0;
};

FeatureTracker::FeatureTracker(common::CameraIntrinsics camera, FeatureTrackerOptions options)
    : impl_(std::make_unique<Impl>(camera, options)) {}
FeatureTracker::~FeatureTracker() = default;
FeatureTracker::FeatureTracker(FeatureTracker&&) noexcept = default;
FeatureTracker& FeatureTracker::operator=(FeatureTracker&&) noexcept = default;

const std::vector<TrackedFeature>& FeatureTracker::Track(const common::RgbdFrame& frame,
                                                         const std::vector<std::uint8_t>* ignore) {
  return impl_->Track(frame, ignore);
}
const std::vector<TrackedFeature>& FeatureTracker::features() const { return impl_->features(); }
const common::CameraIntrinsics& FeatureTracker::camera() const { return impl_->camera(); }

}  // namespace ipsim::estimator
