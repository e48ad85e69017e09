#include "world/contact_geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

namespace ipsim::world {

namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using CgalTriangles = std::vector<Kernel::Triangle_3>;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, CgalTriangles::const_iterator>;
using AabbTree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

}  // namespace

struct ContactMesh::Tree {
  CgalTriangles triangles;
  AabbTree tree;
};

ContactMesh::ContactMesh(TriangleMesh mesh, double sheet_thickness)
    : mesh_(std::move(mesh)), sheet_thickness_(sheet_thickness), tree_(std::make_unique<Tree>()) {
  if (!(sheet_thickness_ >= 0.0))
    throw std::invalid_argument("contact mesh: the sheet thickness must not be negative");
  if (mesh_.triangles.empty()) throw std::invalid_argument("contact mesh: no triangles");
  const auto point = [this](int index) {
    if (index < 0 || index >= static_cast<int>(mesh_.vertices.size()))
      throw std::invalid_argument("contact mesh: vertex index " + std::to_string(index) +
                                  " out of range");
    const Eigen::Vector3d& v = mesh_.vertices[index];
    return Kernel::Point_3(v.x(), v.y(), v.z());
  };
  for (const Eigen::Vector3i& t : mesh_.triangles) {
    tree_->triangles.emplace_back(point(t[0]), point(t[1]), point(t[2]));
    const Eigen::Vector3d& a = mesh_.vertices[t[0]];
    const Eigen::Vector3d n = (mesh_.vertices[t[1]] - a).cross(mesh_.vertices[t[2]] - a);
    normals_.push_back(n.norm() > 0.0 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::Zero());
  }
  for (const Eigen::Vector3d& v : mesh_.vertices)
    bounding_radius_ = std::max(bounding_radius_, v.norm());
  tree_->tree.insert(tree_->triangles.cbegin(), tree_->triangles.cend());
  tree_->tree.accelerate_distance_queries();
}

ContactMesh::~ContactMesh() = default;

void ContactMesh::ClosestPoint(const Eigen::Vector3d& p_M, Eigen::Vector3d* closest_M,
                               Eigen::Vector3d* normal_M) const {
  const auto [closest, triangle] =
      tree_->tree.closest_point_and_primitive(Kernel::Point_3(p_M.x(), p_M.y(), p_M.z()));
  *closest_M = Eigen::Vector3d(closest.x(), closest.y(), closest.z());
  *normal_M = normals_[static_cast<size_t>(triangle - tree_->triangles.cbegin())];
}

double ContactShape::BoundingRadius() const {
  switch (kind) {
    case Kind::kSphere:
      return radius;
    case Kind::kCapsule:
      return half_length + radius;
    case Kind::kBox:
      return half_extents.norm();
    case Kind::kMesh:
      return mesh ? mesh->bounding_radius() : 0.0;
    case Kind::kDistanceGrid:
      return grid ? grid->BoundingRadius() : 0.0;
  }
  return 0.0;
}

double BoxSignedDistance(const Eigen::Vector3d& half_extents, const Eigen::Vector3d& p_S,
                         Eigen::Vector3d* gradient_S) {
  const Eigen::Vector3d q = p_S.cwiseAbs() - half_extents;
  const Eigen::Vector3d outside = q.cwiseMax(0.0);
  const double outside_distance = outside.norm();
  if (outside_distance > 0.0) {
    if (gradient_S) {
      *gradient_S = outside / outside_distance;
      for (int i = 0; i < 3; ++i)
        if (p_S[i] < 0.0) (*gradient_S)[i] = -(*gradient_S)[i];
    }
    return outside_distance;
  }
  // Inside: the nearest face is the one with the largest (least negative) q.
  int axis = 0;
  q.maxCoeff(&axis);
  if (gradient_S) {
    gradient_S->setZero();
    (*gradient_S)[axis] = p_S[axis] < 0.0 ? -1.0 : 1.0;
  }
  return q[axis];
}

void ClosestSegmentParameters(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                              const Eigen::Vector3d& q0, const Eigen::Vector3d& q1, double* s,
                              double* t) {
  // The classic clamped solution of the 2x2 least-squares problem (Ericson, Real-Time
  // Collision Detection, 5.1.9), written out for degenerate (point) segments too.
  const Eigen::Vector3d d1 = p1 - p0;
  const Eigen::Vector3d d2 = q1 - q0;
  const Eigen::Vector3d r = p0 - q0;
  const double a = d1.squaredNorm();
  const double e = d2.squaredNorm();
  const double f = d2.dot(r);
  constexpr double kTiny = 1e-18;
  if (a <= kTiny && e <= kTiny) {
    *s = *t = 0.0;
    return;
  }
  if (a <= kTiny) {
    *s = 0.0;
    *t = std::clamp(f / e, 0.0, 1.0);
    return;
  }
  const double c = d1.dot(r);
  if (e <= kTiny) {
    *t = 0.0;
    *s = std::clamp(-c / a, 0.0, 1.0);
    return;
  }
  const double b = d1.dot(d2);
  const double denominator = a * e - b * b;
  *s = denominator > kTiny ? std::clamp((b * f - c * e) / denominator, 0.0, 1.0) : 0.0;
  *t = (b * *s + f) / e;
  if (*t < 0.0) {
    *t = 0.0;
    *s = std::clamp(-c / a, 0.0, 1.0);
  } else if (*t > 1.0) {
    *t = 1.0;
    *s = std::clamp((b - c) / a, 0.0, 1.0);
  }
}

namespace {

using Kind = ContactShape::Kind;

/// The segment of a sphere (a point) or capsule, in the world.
void Segment(const ContactShape& shape, const common::Pose& X_WS, Eigen::Vector3d* a,
             Eigen::Vector3d* b) {
  const Eigen::Vector3d axis = X_WS.R.col(2) * shape.half_length;
  *a = X_WS.p - axis;
  *b = X_WS.p + axis;
}

/// Segment() expressed in the frame of a shape B at X_WB.
void SegmentIn(const ContactShape& shape, const common::Pose& X_WS, const common::Pose& X_WB,
               Eigen::Vector3d* a_B, Eigen::Vector3d* b_B) {
  Eigen::Vector3d a_W, b_W;
  Segment(shape, X_WS, &a_W, &b_W);
  const common::Pose X_BW = X_WB.inverse();
  *a_B = X_BW * a_W;
  *b_B = X_BW * b_W;
}

/// Where a capsule A (axis s0-s1, radius r) touches B, in the frame the axis is given in:
/// `deepest` is the exact contact at the deepest point of the axis (its depth is the contact's),
/// and the contact point and normal are the depth-weighted means over `samples` points along the
/// axis, `signed_distance(q, &n)` giving B's signed distance at q and its outward normal there.
/// A single deepest point jumps along the axis wherever the depth is flat along it (a finger lying
/// on a face, or parallel to a bar), which makes the contact torque, and so the dynamics, jump:
/// the means move continuously with the state. Where no sample is in contact yet (the contact
/// patch is narrower than the samples' spacing, at depths of hundredths of a millimetre) the
/// deepest point stands.
/// Samples along a capsule's axis for SmoothContact(): about 1.3 mm apart on a finger segment.
constexpr int kAxisSamples = 17;

/// One point of a capsule's axis with B's signed distance and outward normal there.
struct AxisSample {
  Eigen::Vector3d q, n;
  double distance = 0.0;
};

/// SmoothContact()'s blend of samples already evaluated.
ContactPoint BlendAxisSamples(const AxisSample* samples, int count, double radius,
                              const ContactPoint& deepest) {
  Eigen::Vector3d point_sum = Eigen::Vector3d::Zero(), normal_sum = Eigen::Vector3d::Zero();
  double weight_sum = 0.0;
  for (int i = 0; i < count; ++i) {
    const AxisSample& sample = samples[i];
    const double depth = radius - sample.distance;
    if (depth <= 0.0) continue;
    point_sum += depth * (sample.q - sample.n * (sample.distance + 0.5 * depth));
    normal_sum += depth * sample.n;
    weight_sum += depth;
  }
  if (!(weight_sum > 0.0) || !(normal_sum.norm() > 1e-12)) return deepest;
  return ContactPoint{point_sum / weight_sum, normal_sum.normalized(), deepest.depth};
}

/// The i-th of `samples` points evenly along s0-s1, ends included.
Eigen::Vector3d AxisPoint(const Eigen::Vector3d& s0, const Eigen::Vector3d& s1, int i,
                          int samples) {
  return s0 + (static_cast<double>(i) / (samples - 1)) * (s1 - s0);
}

template <typename SignedDistance>
ContactPoint SmoothContact(const Eigen::Vector3d& s0, const Eigen::Vector3d& s1, double radius,
                           const ContactPoint& deepest, int samples,
                           const SignedDistance& signed_distance) {
  AxisSample evaluated[kAxisSamples];
  samples = std::min(samples, kAxisSamples);
  for (int i = 0; i < samples; ++i) {
    evaluated[i].q = AxisPoint(s0, s1, i, samples);
    evaluated[i].distance = signed_distance(evaluated[i].q, &evaluated[i].n);
  }
  return BlendAxisSamples(evaluated, samples, radius, deepest);
}

std::optional<ContactPoint> RoundRound(const ContactShape& a, const common::Pose& X_WA,
                                       const ContactShape& b, const common::Pose& X_WB) {
  Eigen::Vector3d a0, a1, b0, b1;
  Segment(a, X_WA, &a0, &a1);
  Segment(b, X_WB, &b0, &b1);
  double s = 0.0, t = 0.0;
  ClosestSegmentParameters(a0, a1, b0, b1, &s, &t);
  const Eigen::Vector3d pa = a0 + s * (a1 - a0);
  const Eigen::Vector3d pb = b0 + t * (b1 - b0);
  const Eigen::Vector3d d = pa - pb;
  const double distance = d.norm();
  const double depth = a.radius + b.radius - distance;
  if (depth <= 0.0) return std::nullopt;
  // Coincident axes have no preferred normal; any is as good, pick B's x.
  const Eigen::Vector3d n = distance > 1e-12 ? Eigen::Vector3d(d / distance) : X_WB.R.col(0);
  const ContactPoint deepest{pb + n * (b.radius - 0.5 * depth), n, depth};
  if (!(a.half_length > 0.0)) return deepest;
  // B as the surface of its segment's radius-b.radius tube.
  return SmoothContact(a0, a1, a.radius, deepest, kAxisSamples,
                       [&](const Eigen::Vector3d& q, Eigen::Vector3d* normal) {
                         double s_q = 0.0, t_q = 0.0;
                         ClosestSegmentParameters(q, q, b0, b1, &s_q, &t_q);
                         const Eigen::Vector3d off = q - (b0 + t_q * (b1 - b0));
                         const double r = off.norm();
                         *normal = r > 1e-12 ? Eigen::Vector3d(off / r) : n;
                         return r - b.radius;
                       });
}

/// A sphere or capsule A against a box B. The box's signed distance is convex and so is its
/// restriction to A's segment, so a ternary search finds the segment point that dips deepest.
std::optional<ContactPoint> RoundBox(const ContactShape& a, const common::Pose& X_WA,
                                     const ContactShape& box, const common::Pose& X_WB) {
  Eigen::Vector3d s0, s1;
  SegmentIn(a, X_WA, X_WB, &s0, &s1);
  const auto distance_at = [&](double t) {
    return BoxSignedDistance(box.half_extents, s0 + t * (s1 - s0), nullptr);
  };
  // Cheap rejection: the segment's midpoint is farther from the box than half the segment plus
  // the radius (the box's signed distance is 1-Lipschitz).
  if (distance_at(0.5) > a.half_length + a.radius) return std::nullopt;
  double lo = 0.0, hi = 1.0;
  if (a.half_length > 0.0) {
    // Golden-section search: one new evaluation per iteration; 30 iterations shrink the bracket
    // to 0.618^30 ~ 5e-7 of the segment, well below a micrometre for a finger segment.
    constexpr double kInverseGolden = 0.6180339887498949;
    double m1 = hi - kInverseGolden * (hi - lo);
    double m2 = lo + kInverseGolden * (hi - lo);
    double f1 = distance_at(m1);
    double f2 = distance_at(m2);
    for (int i = 0; i < 30; ++i) {
      if (f1 < f2) {
        hi = m2;
        m2 = m1;
        f2 = f1;
        m1 = hi - kInverseGolden * (hi - lo);
        f1 = distance_at(m1);
      } else {
        lo = m1;
        m1 = m2;
        f1 = f2;
        m2 = lo + kInverseGolden * (hi - lo);
        f2 = distance_at(m2);
      }
    }
  }
  const double t = 0.5 * (lo + hi);
  const Eigen::Vector3d p_B = s0 + t * (s1 - s0);
  Eigen::Vector3d n_B;
  const double signed_distance = BoxSignedDistance(box.half_extents, p_B, &n_B);
  const double depth = a.radius - signed_distance;
  if (depth <= 0.0) return std::nullopt;
  ContactPoint contact_B{p_B - n_B * (signed_distance + 0.5 * depth), n_B, depth};
  if (a.half_length > 0.0)
    contact_B = SmoothContact(s0, s1, a.radius, contact_B, kAxisSamples,
                              [&](const Eigen::Vector3d& q, Eigen::Vector3d* normal) {
                                return BoxSignedDistance(box.half_extents, q, normal);
                              });
  return ContactPoint{X_WB * contact_B.p_W, X_WB.R * contact_B.n_W, depth};
}

/// A sphere or capsule A against a mesh B: alternating projection between A's segment and the
/// mesh from the segment's middle, then the signed distance there (negative behind the nearest
/// triangle).
std::optional<ContactPoint> RoundMesh(const ContactShape& a, const common::Pose& X_WA,
                                      const ContactShape& b, const common::Pose& X_WB) {
  Eigen::Vector3d s0, s1;
  SegmentIn(a, X_WA, X_WB, &s0, &s1);
  const Eigen::Vector3d d = s1 - s0;
  const double length2 = d.squaredNorm();
  double t = 0.5;
  Eigen::Vector3d p = s0 + t * d, closest, normal;
  b.mesh->ClosestPoint(p, &closest, &normal);
  for (int i = 0; i < 8 && length2 > 0.0; ++i) {
    const double next = std::clamp((closest - s0).dot(d) / length2, 0.0, 1.0);
    if (std::abs(next - t) * std::sqrt(length2) < 1e-7) break;
    t = next;
    p = s0 + t * d;
    b.mesh->ClosestPoint(p, &closest, &normal);
  }
  const Eigen::Vector3d offset = p - closest;
  const double distance = offset.norm();
  const bool inside = b.mesh->IsBehind(offset, normal, distance);
  const double signed_distance = inside ? -distance : distance;
  const double depth = a.radius - signed_distance;
  if (depth <= 0.0) return std::nullopt;
  Eigen::Vector3d n_B = normal;
  if (distance > 1e-12) n_B = (inside ? -offset : offset) / distance;
  ContactPoint contact_B{closest - n_B * (0.5 * depth), n_B, depth};
  if (length2 > 0.0)
    contact_B = SmoothContact(s0, s1, a.radius, contact_B, kAxisSamples,
                              [&](const Eigen::Vector3d& q, Eigen::Vector3d* n_q) {
                                Eigen::Vector3d c_q, face;
                                b.mesh->ClosestPoint(q, &c_q, &face);
                                const Eigen::Vector3d off = q - c_q;
                                const double r = off.norm();
                                const bool behind = b.mesh->IsBehind(off, face, r);
                                *n_q =
                                    r > 1e-12 ? Eigen::Vector3d((behind ? -off : off) / r) : face;
                                return behind ? -r : r;
                              });
  return ContactPoint{X_WB * contact_B.p_W, X_WB.R * contact_B.n_W, depth};
}

/// A sphere or capsule A against a distance grid B: the deepest of samples along A's segment,
/// then the depth-weighted blend of every sample that dips in.
std::optional<ContactPoint> RoundGrid(const ContactShape& a, const common::Pose& X_WA,
                                      const ContactShape& b, const common::Pose& X_WB) {
  Eigen::Vector3d s0, s1;
  SegmentIn(a, X_WA, X_WB, &s0, &s1);
  const bool segment = (s1 - s0).squaredNorm() > 0.0;
  const int samples = segment ? kAxisSamples : 1;
  AxisSample evaluated[kAxisSamples];
  const auto evaluate = [&](int i) {
    AxisSample& sample = evaluated[i];
    sample.q = samples == 1 ? s0 : AxisPoint(s0, s1, i, samples);
    sample.distance = b.grid->Evaluate(sample.q, &sample.n);
  };
  static_assert(kAxisSamples % 4 == 1, "the rejection's probes are samples");
  if (segment) {
    // Cheap rejection: every sample lies within a quarter of the segment of one of the ends or
    // the middle, and the grid's distance is (1 + sqrt 3)-Lipschitz (trilinear between centres
    // whose values differ by at most a cell per cell, plus the distance beyond the grid).
    constexpr int kMiddle = kAxisSamples / 2;
    for (int i : {0, kMiddle, kAxisSamples - 1}) evaluate(i);
    const double nearest = std::min(
        {evaluated[0].distance, evaluated[kMiddle].distance, evaluated[kAxisSamples - 1].distance});
    constexpr double kLipschitz = 2.7320508075688772 * (1.0 + 1e-6);
    if (nearest - kLipschitz * 0.25 * (s1 - s0).norm() > a.radius) return std::nullopt;
    for (int i = 1; i < kAxisSamples - 1; ++i)
      if (i != kMiddle) evaluate(i);
  } else {
    evaluate(0);
  }
  int deepest = 0;
  for (int i = 1; i < samples; ++i)
    if (evaluated[i].distance < evaluated[deepest].distance) deepest = i;
  const double deepest_distance = evaluated[deepest].distance;
  const double depth = a.radius - deepest_distance;
  if (depth <= 0.0) return std::nullopt;
  ContactPoint contact_B{
      evaluated[deepest].q - evaluated[deepest].n * (deepest_distance + 0.5 * depth),
      evaluated[deepest].n, depth};
  if (segment) contact_B = BlendAxisSamples(evaluated, kAxisSamples, a.radius, contact_B);
  return ContactPoint{X_WB * contact_B.p_W, X_WB.R * contact_B.n_W, depth};
}

}  // namespace

bool ContactSupported(const ContactShape& a, const ContactShape& b) {
  const auto round = [](const ContactShape& s) {
    return s.kind == Kind::kSphere || s.kind == Kind::kCapsule;
  };
  return round(a) || round(b);
}

std::optional<ContactPoint> FindContact(const ContactShape& a, const common::Pose& X_WA,
                                        const ContactShape& b, const common::Pose& X_WB) {
  if (!ContactSupported(a, b)) return std::nullopt;
  // At least one of the two is round; the other's kind picks the test. A round B on a box or
  // mesh A is that test with the roles swapped and the normal turned around.
  const auto against = [](const ContactShape& round, const common::Pose& X_WR,
                          const ContactShape& other, const common::Pose& X_WO) {
    switch (other.kind) {
      case Kind::kBox:
        return RoundBox(round, X_WR, other, X_WO);
      case Kind::kMesh:
        return RoundMesh(round, X_WR, other, X_WO);
      case Kind::kDistanceGrid:
        return RoundGrid(round, X_WR, other, X_WO);
      case Kind::kSphere:
      case Kind::kCapsule:
        break;
    }
    return RoundRound(round, X_WR, other, X_WO);
  };
  const bool a_round = a.kind == Kind::kSphere || a.kind == Kind::kCapsule;
  if (a_round) return against(a, X_WA, b, X_WB);
  std::optional<ContactPoint> contact = against(b, X_WB, a, X_WA);
  if (contact) contact->n_W = -contact->n_W;
  return contact;
}

std::vector<ContactShape> ContactShapesOf(const Link& link) {
  std::vector<ContactShape> shapes;
  for (const Shape& shape : link.shapes) {
    ContactShape contact;
    contact.X_BS = shape.X_LG;
    if (const auto* box = std::get_if<Box>(&shape.geometry)) {
      contact.kind = Kind::kBox;
      contact.half_extents = box->size / 2.0;
    } else if (const auto* cylinder = std::get_if<Cylinder>(&shape.geometry)) {
      contact.kind = Kind::kCapsule;
      contact.radius = cylinder->radius;
      contact.half_length = std::max(0.0, cylinder->length / 2.0 - cylinder->radius);
    } else {
      const auto& mesh = std::get<Mesh>(shape.geometry);
      if (mesh.solid) {
        contact.kind = Kind::kDistanceGrid;
        contact.grid = mesh.solid;
        contact.X_BS = shape.X_LG * mesh.X_MF;
        shapes.push_back(contact);
        continue;
      }
      contact.kind = Kind::kMesh;
      contact.mesh =
          mesh.prepared ? mesh.prepared
                        : std::make_shared<const ContactMesh>(LoadMesh(mesh), mesh.sheet_thickness);
    }
    shapes.push_back(contact);
  }
  return shapes;
}

void PrepareContactMeshes(ArticulatedObject* object) {
  for (Link& link : object->links)
    for (Shape& shape : link.shapes)
      if (auto* mesh = std::get_if<Mesh>(&shape.geometry); mesh && !mesh->solid)
        mesh->prepared =
            std::make_shared<const ContactMesh>(LoadMesh(*mesh), mesh->sheet_thickness);
}

}  // namespace ipsim::world
