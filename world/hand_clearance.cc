#include "world/hand_clearance.h"

#include <algorithm>

namespace ipsim::world {

HandClearance::HandClearance(const ArticulatedObject& object, const SoftHandDescription& hand) {
  // With every finger joint at 0 a segment's frame is its parent's moved to the joint's
  // location, so a segment sits at the sum of its chain's joint locations up to it.
  std::vector<Eigen::Vector3d> p_HB{Eigen::Vector3d::Zero()};
  for (const FingerChain& chain : FingerChains(hand)) {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (int s = 0; s < hand.segments; ++s) {
      p += SegmentJointLocation(hand, chain, s);
      p_HB.push_back(p);
    }
  }
  for (const HandContactShape& shape : HandContactShapes(hand)) {
    const common::Pose X_HB{Eigen::Matrix3d::Identity(), p_HB.at(shape.body)};
    hand_H_.emplace_back(shape, X_HB * shape.shape.X_BS);
  }
  const std::vector<common::Pose> X_WL = LinkPosesAtRest(object);
  for (size_t l = 0; l < object.links.size(); ++l)
    for (const ContactShape& shape : ContactShapesOf(object.links[l]))
      object_W_.emplace_back(shape, X_WL[l] * shape.X_BS);
}

template <typename Visit>
void HandClearance::ForEachContact(const common::Pose& X_WH, Visit visit) const {
  for (const auto& [hand_shape, X_HS] : hand_H_) {
    const common::Pose X_WS = X_WH * X_HS;
    for (const auto& [object_shape, X_WO] : object_W_) {
      if (!hand_shape.Meets(object_shape)) continue;
      const double reach = hand_shape.shape.BoundingRadius() + object_shape.BoundingRadius();
      if ((X_WS.p - X_WO.p).squaredNorm() > reach * reach) continue;
      if (const std::optional<ContactPoint> contact =
              FindContact(hand_shape.shape, X_WS, object_shape, X_WO))
        if (!visit(contact->depth)) return;
    }
  }
}

double HandClearance::Penetration(const common::Pose& X_WH) const {
  double deepest = 0.0;
  ForEachContact(X_WH, [&](double depth) {
    deepest = std::max(deepest, depth);
    return true;
  });
  return deepest;
}

bool HandClearance::Fits(const common::Pose& X_WH, double tolerance) const {
  bool fits = true;
  ForEachContact(X_WH, [&](double depth) { return fits = depth <= tolerance; });
  return fits;
}

}  // namespace ipsim::world
