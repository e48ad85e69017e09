#include "common/joint.h"

namespace ipsim::common {

const char* ToString(JointType type) {
  switch (type) {
    case JointType::kRigid:
      return "rigid";
    case JointType::kPrismatic:
      return "prismatic";
    case JointType::kRevolute:
      return "revolute";
    case JointType::kDisconnected:
      return "disconnected";
  }
  return "unknown";
}

std::optional<JointType> ParseJointType(std::string_view name) {
  for (JointType type :
       {JointType::kRigid, JointType::kPrismatic, JointType::kRevolute, JointType::kDisconnected})
    if (name == ToString(type)) return type;
  return std::nullopt;
}

}  // namespace ipsim::common
