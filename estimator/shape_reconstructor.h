#pragma once

/// @file
/// The geometric part of the estimator (the paper's reference [20]): the depth points that move
/// with each tracked rigid body, gathered in the body's own frame over the frames, and a triangle
/// mesh reconstructed from them (CGAL's jet smoothing and Delaunay tetrahedralization, an alpha
/// complex classified by geometry alone). The static environment around the moving parts (the
/// cabinet's front) is meshed from the depth it showed throughout.

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/camera.h"
#include "common/joint.h"
#include "common/name_value.h"
#include "common/rgbd_frame.h"
#include "estimator/feature_tracker.h"
#include "estimator/rigid_body_tracker.h"
#include "world/distance_grid.h"
#include "world/mesh_io.h"

namespace ipsim::estimator {

/// Parameters of ShapeReconstructor. Distances in metres, angles in radians.
struct ShapeOptions {
  /// Whether depth points are gathered at all (off: no link has a mesh).
  bool enabled = true;
  /// Every this-many pixel along a row and a column is looked at.
  int pixel_stride = 2;
  /// A pixel shows a moving part where it is at least change_threshold_m +
  /// change_threshold_per_m2 z² nearer the camera than in the first frame (a part moving into
  /// view covers what was behind it; what it uncovers lies farther and belongs to the
  /// environment). The quadratic part keeps the depth noise of far surfaces out: some three
  /// standard deviations of a structured-light camera's.
  double change_threshold_m = 0.01;
  double change_threshold_per_m2 = 0.006;
  /// A moving part's points are gathered only at its keyframes: when it moved this far or turned
  /// this much relative to the camera since its last keyframe. Static points seen at successive
  /// keyframes then fall into different cells of the part's frame and never pile up.
  double keyframe_translation_m = 0.005;
  double keyframe_rotation_rad = 0.02;
  /// A changed pixel goes to the moving body with the nearest supporting feature, if one lies
  /// within this.
  double max_feature_distance_m = 0.25;
  /// A pixel that is not nearer than in the first frame (a surface sliding along itself: a
  /// drawer's inside) is the part's if its texture moved with it: at an earlier keyframe where
  /// the part carried it at least texture_shift_m away, the carried place matches its depth and
  /// its colour within texture_color_tolerance (sum over R, G, B of the differences), and its
  /// place now does not. 0: no such test.
  double texture_shift_m = 0.02;
  int texture_color_tolerance = 24;
  /// Edge of the cells that points are averaged in.
  double voxel_m = 0.004;
  /// A cell of a moving part is kept if points fell into it at this many of its keyframes.
  int min_keyframes_per_cell = 2;
  /// The environment is meshed within this of the moving parts' points.
  double environment_margin_m = 0.12;
  /// Fewest points (kept cells) for a mesh; fewer give no mesh, with the reason.
  int min_points = 60;
  /// Neighbours of CGAL's jet smoothing of the points before meshing (0: no smoothing).
  int smoothing_neighbors = 12;
  /// Triangles with an edge longer than this many cell edges are not part of the surface.
  double max_edge_cells = 3.5;
  /// Whether the boundary of the space the camera never saw through is meshed (BodyShape::
  /// unseen_W): the farthest depth that each pixel showed in unseen_confirm_frames successive
  /// frames, pushed back by unseen_margin_m + unseen_margin_per_m2 z², on a grid of every
  /// unseen_grid_step-th looked-at pixel. No margin by default: the farthest of confirmed depths
  /// already lies behind a static face (median +0.9 mm, p90 +2.7 mm at 1.3 m), and a margin let
  /// the models' hands start where the true cabinet is (a 1-cm slot under the top board).
  bool unseen_space = true;
  int unseen_confirm_frames = 3;
  double unseen_margin_m = 0.0;
  double unseen_margin_per_m2 = 0.0;
  int unseen_grid_step = 2;
  /// A pixel that never showed a depth (the arm in front of it in every frame) takes the least
  /// of the farthest depths its seen neighbours show, up to unseen_fill_pixels looked-at pixels
  /// away (FillNeverSeen): what hid behind the arm throughout is not known to be free. 0 (the
  /// default): such pixels leave their rays free.
  int unseen_fill_pixels = 0;
  /// The unseen space is solid this deep behind its boundary (along each pixel's ray): deeper
  /// than a finger pushes in within a step, shallow enough that the boundary's border does not
  /// claim the space behind the whole scene.
  double unseen_depth_m = 0.06;
  /// A moving part's keyframes carve it: a point that carve_views of them saw through (the
  /// camera showed a surface farther than where the part then carried it, by more than
  /// carve_margin_m + carve_margin_per_m2 z², some three standard deviations of one reading) is
  /// not the part's. They also bound its solid (BodyShape::solid_S): behind its seen surface, no
  /// deeper than solid_depth_m, where they did not see through. 0 views: no carving, no solid.
  int carve_views = 2;
  double carve_margin_m = 0.003;
  double carve_margin_per_m2 = 0.003;
  double solid_depth_m = 0.02;
  /// Beyond the seen surface's borders the solid goes on, as deep behind the surface's plane, up
  /// to solid_extension_m into space that no view saw through (not a keyframe, nor the reference
  /// frame where the part rested) and in front of no seen surface: a board whose edge hid behind
  /// the arm throughout has no edge there to grasp. 0: the solid ends at the borders.
  double solid_extension_m = 0.08;

  /// Declares every field once, for the scenario reader and writer and the docs.
  template <typename Archive>
  void Serialize(Archive* a) {
    using common::Field;
    a->Visit(Field("enabled", &enabled).Doc("Gather depth points and mesh the links."));
    a->Visit(Field("pixel_stride", &pixel_stride)
                 .AtLeast(1)
                 .Doc("Every this-many pixel along a row and a column is looked at."));
    a->Visit(Field("change_threshold_m", &change_threshold_m)
                 .Unit("m")
                 .Positive()
                 .Doc("A pixel this much nearer than in the first frame shows a moving part."));
    a->Visit(Field("change_threshold_per_m2", &change_threshold_per_m2)
                 .Unit("1/m")
                 .NonNegative()
                 .Doc("... plus this times the depth squared (the depth noise of far surfaces)."));
    a->Visit(
        Field("keyframe_translation_m", &keyframe_translation_m)
            .Unit("m")
            .Positive()
            .Doc("A part's points are gathered when it moved this far since its last keyframe."));
    a->Visit(Field("keyframe_rotation_rad", &keyframe_rotation_rad)
                 .Unit("rad")
                 .Positive()
                 .Doc("... or turned this much."));
    a->Visit(Field("max_feature_distance_m", &max_feature_distance_m)
                 .Unit("m")
                 .Positive()
                 .Doc("A changed pixel joins the body of the nearest feature within this."));
    a->Visit(Field("texture_shift_m", &texture_shift_m)
                 .Unit("m")
                 .NonNegative()
                 .Doc("Shift after which a sliding surface's texture tells it moved (0: off)."));
    a->Visit(Field("texture_color_tolerance", &texture_color_tolerance)
                 .AtLeast(0)
                 .Doc("Colour difference (sum over R, G, B) that still matches."));
    a->Visit(Field("voxel_m", &voxel_m)
                 .Unit("m")
                 .Positive()
                 .Doc("Edge of the cells points are averaged in."));
    a->Visit(Field("min_keyframes_per_cell", &min_keyframes_per_cell)
                 .AtLeast(1)
                 .Doc("A moving part's cell is kept if points fell in it at this many keyframes."));
    a->Visit(Field("environment_margin_m", &environment_margin_m)
                 .Unit("m")
                 .NonNegative()
                 .Doc("The environment is meshed within this of the moving parts."));
    a->Visit(Field("min_points", &min_points)
                 .AtLeast(3)
                 .Doc("Fewest points for a mesh; fewer give none, with the reason."));
    a->Visit(Field("smoothing_neighbors", &smoothing_neighbors)
                 .NonNegative()
                 .Doc("Neighbours of the jet smoothing before meshing (0: none)."));
    a->Visit(Field("max_edge_cells", &max_edge_cells)
                 .Positive()
                 .Doc("Longest triangle edge of the surface, in cell edges."));
    a->Visit(Field("unseen_space", &unseen_space)
                 .Doc("Mesh the boundary of the space near the moving parts that the camera never "
                      "saw through; the selector's models take what lies behind it as solid."));
    a->Visit(Field("unseen_confirm_frames", &unseen_confirm_frames)
                 .AtLeast(1)
                 .Doc("A pixel's depth counts as seen through once it showed it (or farther) in "
                      "this many successive frames (keeps single noisy far readings out)."));
    a->Visit(Field("unseen_margin_m", &unseen_margin_m)
                 .Unit("m")
                 .NonNegative()
                 .Doc("The boundary lies this much behind the farthest depth seen ..."));
    a->Visit(Field("unseen_margin_per_m2", &unseen_margin_per_m2)
                 .Unit("1/m")
                 .NonNegative()
                 .Doc("... plus this times the depth squared (the depth noise)."));
    a->Visit(Field("unseen_grid_step", &unseen_grid_step)
                 .AtLeast(1)
                 .Doc("The boundary's vertices lie on every this-many looked-at pixel."));
    a->Visit(Field("unseen_fill_pixels", &unseen_fill_pixels)
                 .AtLeast(0)
                 .Doc("A pixel never seen (the arm in front throughout) takes the nearest depth "
                      "its seen neighbours up to this many looked-at pixels away show (0: its ray "
                      "stays free)."));
    a->Visit(Field("unseen_depth_m", &unseen_depth_m)
                 .Unit("m")
                 .Positive()
                 .Doc("The unseen space is solid this deep behind its boundary."));
    a->Visit(Field("carve_views", &carve_views)
                 .AtLeast(0)
                 .Doc("Keyframes that must see through a point of a moving part to carve it away "
                      "or to keep it out of the part's solid (0: no carving, no solid)."));
    a->Visit(Field("carve_margin_m", &carve_margin_m)
                 .Unit("m")
                 .NonNegative()
                 .Doc("A keyframe sees through a point when it shows a surface this much farther "
                      "..."));
    a->Visit(Field("carve_margin_per_m2", &carve_margin_per_m2)
                 .Unit("1/m")
                 .NonNegative()
                 .Doc("... plus this times the depth squared (one reading's noise)."));
    a->Visit(Field("solid_depth_m", &solid_depth_m)
                 .Unit("m")
                 .Positive()
                 .Doc("A moving part's solid reaches this deep behind its seen surface, where the "
                      "keyframes did not see through (thicker than household boards)."));
    a->Visit(Field("solid_extension_m", &solid_extension_m)
                 .Unit("m")
                 .NonNegative()
                 .Doc("The solid goes on this far beyond the seen surface's borders, as a board, "
                      "into space no view saw through (0: it ends at the borders)."));
  }
};

/// The shape of one tracked body.
struct BodyShape {
  int body = 0;  ///< Tracked body id (0: the static environment).
  /// The surface in the world frame W, where the body is at the time of the reconstruction; its
  /// triangles face the camera (outward normals by the mesh convention). Empty without a mesh.
  world::TriangleMesh mesh_W;
  int num_points = 0;     ///< Points (averaged cells) the mesh was built from.
  int num_keyframes = 0;  ///< Keyframes that contributed (1 for the environment).
  /// Empty with a mesh; otherwise why there is none (too few points, not gathered).
  std::string note;
  /// The environment's only (empty for the moving bodies): where the camera never saw through
  /// near the moving parts, in W. Its triangles lie on the farthest surface each pixel ever
  /// showed (pushed back by the depth noise's margin) and face the camera, with walls where
  /// neighbouring pixels saw to different depths; what lies behind it may be solid (a cabinet's
  /// wall hidden behind a drawer's front), so a hand must not count on passing there.
  world::TriangleMesh unseen_W;
  /// The same space as a solid (UnseenSpaceSolid): a signed distance grid in the camera's frame
  /// C at X_WC, solid along each pixel's ray from the boundary to unseen_depth_m behind it. This
  /// is what contact meets: a mesh's nearest triangle misjudges points beside its walls.
  std::shared_ptr<const world::SignedDistanceGrid> unseen_solid_C;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  double unseen_depth_m = 0.06;  ///< ShapeOptions::unseen_depth_m it was built with.
  /// The moving bodies' only: the solid the seen surface belongs to as far as the keyframes
  /// tell (SeenSolid), in a frame S fixed to the body at X_WS (where it was at the
  /// reconstruction, as mesh_W) whose axes lie along the surface's dominant faces
  /// (DominantFaceAxes): a grid askew to a board's faces would carve them into steps a finger can
  /// catch on. Unset without a mesh or with ShapeOptions::carve_views 0.
  std::shared_ptr<const world::SignedDistanceGrid> solid_S;
  /// The same solid gone on beyond the surface's borders into space no view saw
  /// (ShapeOptions::solid_extension_m), in S; unset where that adds nothing. Sampled models take
  /// this one unless asked not to (ObjectSampleOptions::extended_solid).
  std::shared_ptr<const world::SignedDistanceGrid> extended_solid_S;
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
};

/// One keyframe of a moving body: where it was (X_CB, camera frame C) and what the static
/// camera showed then, every ShapeOptions::pixel_stride-th pixel of every stride-th row (depth
/// in metres, NaN on the robot and where no return came; colour three bytes a pixel).
struct BodyView {
  Eigen::Isometry3d X_CB = Eigen::Isometry3d::Identity();
  std::vector<float> depth_m;
  std::vector<std::uint8_t> rgb;
};

/// How many of `views` saw through the body-frame point p_B: where the body then carried it,
/// the camera showed a surface farther than it by more than ShapeOptions::carve_margin_m +
/// carve_margin_per_m2 z². Views where it falls outside the image or on no reading do not
/// count.
int ViewsSeeingThrough(const common::CameraIntrinsics& intrinsics, const ShapeOptions& options,
                       const std::vector<BodyView>& views, const Eigen::Vector3d& p_B);

/// The axes of a frame along the dominant faces of `mesh` (its columns, a rotation in the mesh's
/// frame): the first along the normal that most of the surface's area faces (either way), the
/// second along the most area among the normals square to it, then refined so that the area
/// whose normals lie within 20 degrees of an axis is best aligned with it. A box's faces give its
/// own axes. With one face only the second axis is some direction in it; without triangles,
/// identity.
Eigen::Matrix3d DominantFaceAxes(const world::TriangleMesh& mesh);

/// The solid that the seen surface `mesh_B` (body frame B, triangles facing the camera) belongs
/// to as far as `views` tell: on a grid of ShapeOptions::voxel_m cells over the surface's bounds
/// (widened by solid_depth_m and a cell), a cell is solid where its centre lies behind the
/// nearest triangle, within solid_depth_m of it, and fewer than carve_views views saw through it
/// (ViewsSeeingThrough). What the camera saw around a part (the gap behind a handle's bar) is not
/// solid; what it could not see behind the surface is, as deep as a board. Beyond the surface's
/// borders the board goes on (ShapeOptions::solid_extension_m) where none of `views` and
/// `extension_views` (the reference frame, where the part rested) saw through. An empty mesh
/// gives an empty grid.
world::SignedDistanceGrid SeenSolid(const common::CameraIntrinsics& intrinsics,
                                    const ShapeOptions& options, const std::vector<BodyView>& views,
                                    const world::TriangleMesh& mesh_B,
                                    const std::vector<BodyView>& extension_views = {});

/// A part's solid without and with its extension (SeenSolidWithExtension).
struct SeenSolids {
  world::SignedDistanceGrid seen;  ///< Behind the seen surface only.
  /// With the extension beyond its borders; unset where the extension took no cell.
  std::optional<world::SignedDistanceGrid> extended;
};

/// SeenSolid() both without the extension and with it, from one pass over the grid (the seen
/// solid is the extension's start).
SeenSolids SeenSolidWithExtension(const common::CameraIntrinsics& intrinsics,
                                  const ShapeOptions& options, const std::vector<BodyView>& views,
                                  const world::TriangleMesh& mesh_B,
                                  const std::vector<BodyView>& extension_views);

/// Per pixel, the farthest depth that a static camera saw in some run of `confirm_frames`
/// successive frames: the camera saw through everything nearer along that pixel's ray at some
/// time. A single noisy far reading does not count, nor does a pixel without a return (depth 0
/// or NaN: no return, or the robot in front).
class FarthestSeenDepth {
 public:
  explicit FarthestSeenDepth(int confirm_frames = 3) : confirm_frames_(confirm_frames) {}
  /// Folds in one frame's depth (metres, the same pixels every frame). Throws
  /// std::invalid_argument for a frame of another size than the first.
  void Add(std::vector<float> depth_m);
  /// Per pixel the farthest confirmed depth, NaN where none; empty before the first frame.
  const std::vector<float>& farthest() const { return farthest_; }
  /// Space known free without a camera's confirmation (where the robot's hand passed): the
  /// pixel's farthest depth becomes at least `depth_m`. Ignored before the first frame or for a
  /// pixel out of range.
  void ExtendTo(std::size_t pixel, float depth_m);

 private:
  int confirm_frames_;
  std::vector<std::vector<float>> recent_;  ///< The last confirm_frames - 1 frames, newest last.
  std::vector<float> farthest_;
};

/// `farthest_m` (a `width` x `height` grid, NaN where never seen) with its never-seen pixels
/// filled ring by ring from the seen ones: each takes the least of its 8-neighbours filled in an
/// earlier ring, up to `max_rings` rings; farther ones stay NaN. The order of the pixels does
/// not matter.
std::vector<float> FillNeverSeen(std::vector<float> farthest_m, int width, int height,
                                 int max_rings);

/// The boundary of the space a static camera never saw through (BodyShape::unseen_W), in W:
/// over the pixels of the rectangle that the box `near_C` (camera frame C) projects into, taken
/// every `options.unseen_grid_step`-th, a vertex on each pixel's ray at its farthest seen depth
/// (`farthest_m`, a `width` x `height` grid of the camera's pixels taken every
/// `options.pixel_stride`-th) pushed back by the margin, held where the ray leaves the box, and
/// two triangles per grid square facing the camera, walls across depth jumps included.
world::TriangleMesh UnseenSpaceBoundary(const common::CameraIntrinsics& intrinsics,
                                        const Eigen::Isometry3d& X_WC, int width, int height,
                                        const std::vector<float>& farthest_m,
                                        const Eigen::AlignedBox3d& near_C,
                                        const ShapeOptions& options);

/// The unseen space of UnseenSpaceBoundary() as a solid in the camera frame C: on a grid over
/// `near_C` (cells of ShapeOptions::voxel_m, coarser where the box would need more than four
/// million), a cell is solid where its centre lies on its pixel's ray behind the farthest depth
/// seen there (pushed back by the margin) and no more than unseen_depth_m behind it. Pixels never
/// seen leave their rays free, as they leave the boundary open.
world::SignedDistanceGrid UnseenSpaceSolid(const common::CameraIntrinsics& intrinsics, int width,
                                           int height, const std::vector<float>& farthest_m,
                                           const Eigen::AlignedBox3d& near_C,
                                           const ShapeOptions& options);

/// Gathers the depth points of every tracked body, frame by frame, and meshes them on request.
class ShapeReconstructor {
 public:
  ShapeReconstructor(const common::CameraCalibration& camera, ShapeOptions options);

  /// Takes one frame's depth (the robot's pixels, nonzero in `ignore` when given, left out) with
  /// the bodies and features the tracker has after it. The first frame is the reference that
  /// tells moving parts from the environment; a new body's poses rebuilt back to its rest place
  /// its part of the reference too. Throws std::invalid_argument for a frame or mask not of the
  /// camera's size.
  void AddFrame(const common::RgbdFrame& frame, const std::vector<std::uint8_t>* ignore,
                const RigidBodyTracker& tracker, const std::vector<TrackedFeature>& features);

  /// The box `box_F` (frame F at X_CF in the camera's frame) is free space, as a hand's volume
  /// where the robot's hand is now: where a pixel's ray crosses it, the space up to where the ray
  /// leaves it counts as seen through for the unseen space (FarthestSeenDepth::ExtendTo). Ignored
  /// before the first frame, with the unseen space off, or with the box partly behind the camera.
  void AddFreeBox(const Eigen::Isometry3d& X_CF, const Eigen::AlignedBox3d& box_F);

  /// The meshes of the moving bodies in `bodies` (placed where they are now) and of the
  /// environment near them (id 0, first), each with its reason where it has none.
  /// `joint_of_body`: the joint (in W) that moves a body, where one is known. A body rested where
  /// its joint's motion takes it back from its pose now: by the displacement its own rebuilt
  /// poses tell (their small rotation off a slide, or slip along a hinge, is the tracker's error
  /// and would tilt the points the reference frame showed at rest), or, where they do not reach
  /// back to its rest (found after it started moving), by the joint's configuration.
  std::vector<BodyShape> Reconstruct(
      const std::vector<RigidBodyEstimate>& bodies,
      const std::map<int, common::JointModel>& joint_of_body = {}) const;

 private:
  /// Points that fell into one cell of a body's frame.
  struct Cell {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Vector3d view_sum = Eigen::Vector3d::Zero();  ///< Camera positions, body frame.
    int count = 0;
    int keyframes = 0;
    int last_keyframe = -1;
  };
  struct BodyCloud {
    std::map<std::int64_t, Cell> cells;
    Eigen::Isometry3d X_CB_last_keyframe = Eigen::Isometry3d::Identity();
    int num_keyframes = 0;
    /// The body's pose when the reference frame was taken, if its rebuilt poses reach its rest.
    bool has_rest_pose = false;
    Eigen::Isometry3d X_CB_rest = Eigen::Isometry3d::Identity();
    /// Some of its keyframes (thinned to at most kMaxKeyframeDepths, spread over the motion).
    std::vector<BodyView> keyframe_depths;
  };
  static constexpr std::size_t kMaxKeyframeDepths = 16;

  std::int64_t CellKey(const Eigen::Vector3d& p) const;
  /// How much nearer or farther than before a surface at depth z must be to have changed.
  double ChangeThreshold(double z) const {
    return options_.change_threshold_m + options_.change_threshold_per_m2 * z * z;
  }
  /// The index into a strided image (BodyView) of the pixel that p_C projects to; false if
  /// p_C is not in front of the camera or falls outside the image.
  bool StridedIndex(const Eigen::Vector3d& p_C, std::size_t* index) const;
  bool IsKeyframe(const BodyCloud& cloud, const Eigen::Isometry3d& X_CB) const;
  /// Where `cloud`'s body (at X_CB now) rested, in C: moved back along `joint` (none: its own
  /// rebuilt rest pose, if any) by the displacement its rebuilt poses tell at its points `kept_B`,
  /// or by the joint's configuration where they do not reach its rest.
  std::optional<Eigen::Isometry3d> RestPose(const BodyCloud& cloud, const Eigen::Isometry3d& X_CB,
                                            const common::JointModel* joint,
                                            const std::vector<Eigen::Vector3d>& kept_B) const;
  /// The first frame's points that stayed where they were in the latest frame, in C.
  std::vector<Eigen::Vector3d> StaticPoints_C() const;
  /// The points, in B, of the reference frame that show `cloud`'s body at rest (at X_CB_rest):
  /// they moved away by the latest frame, lie near the body's kept points `kept_B`, and no
  /// keyframe sees through where the body would have carried them.
  std::vector<Eigen::Vector3d> RestPoints_B(const BodyCloud& cloud,
                                            const Eigen::Isometry3d& X_CB_rest,
                                            const std::vector<Eigen::Vector3d>& kept_B) const;
  /// Whether the point p_B, seen now at pixel (u, v) with colour `rgb`, moved with the body: at
  /// an earlier keyframe where the body had carried it at least texture_shift_m away, its
  /// carried place shows the same depth and colour, and its place now does not.
  bool MovedWithBody(const BodyCloud& cloud, const Eigen::Vector3d& p_B, const Eigen::Vector3d& p_C,
                     int u, int v, const std::uint8_t* rgb) const;
  /// The strided colour of `frame`, three bytes a pixel.
  std::vector<std::uint8_t> StridedColor(const common::RgbdFrame& frame) const;
  /// The strided depth of `frame` with the ignored pixels NaN.
  std::vector<float> StridedDepth(const common::RgbdFrame& frame,
                                  const std::vector<std::uint8_t>& ignore) const;

  common::CameraIntrinsics intrinsics_;
  Eigen::Isometry3d X_WC_;
  ShapeOptions options_;
  int strided_width_ = 0, strided_height_ = 0;  ///< Of the strided images.
  common::RgbdFrame reference_, latest_;        ///< Their depth only.
  std::vector<std::uint8_t> reference_ignore_, latest_ignore_;
  bool has_reference_ = false;
  std::map<int, BodyCloud> clouds_;
  FarthestSeenDepth farthest_seen_;  ///< Over the strided pixels.
};

/// A triangle mesh through `points`: smoothed first (smoothing_neighbors), the triangles of
/// their alpha complex at α = (max_edge_m / 2)² that dangle or bound a solid part on the side of
/// the viewer, each turned to face `view_points[i]` of its vertices (where the points were seen
/// from). The same points give the same mesh in any order and any process. Fewer than four
/// points, or coplanar ones, give an empty mesh. Throws std::invalid_argument when the two
/// vectors differ in size.
world::TriangleMesh ReconstructSurface(const std::vector<Eigen::Vector3d>& points,
                                       const std::vector<Eigen::Vector3d>& view_points,
                                       int smoothing_neighbors, double max_edge_m);

}  // namespace ipsim::estimator
