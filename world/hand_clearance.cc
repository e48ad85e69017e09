#include "world/hand_clearance.h"

#include <algorithm>

namespace ipsim::world {

HandClearance::HandClearance(const ArticulatedObject& object, const SoftHandDescription& hand) {
  // The palm's frame is H; the segments follow it, in HandContactShape::body order.
  std::vector<Eigen::Vector3d> p_HB{Eigen::Vector3d::Zero()};
  for (const Eigen::Vector3d& p : StraightSegmentOrigins(hand)) p_HB.push_back(p);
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
    for (const auto& [object_shape, X_WO] : object_W_)
      if (const std::optional<ContactPoint> contact =
              FindHandContact(hand_shape, X_WS, object_shape, X_WO))
        if (!visit(contact->depth)) return;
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
