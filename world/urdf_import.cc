#include "world/urdf_import.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <urdf_parser/urdf_parser.h>

namespace ipsim::world {
namespace {

common::Pose ToPose(const urdf::Pose& pose) {
  const urdf::Rotation& r = pose.rotation;
  const Eigen::Quaterniond quaternion(r.w, r.x, r.y, r.z);
  return {quaternion.normalized().toRotationMatrix(),
          Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z)};
}

std::string ResolveMeshFile(const std::string& uri, const std::filesystem::path& urdf_folder,
                            const std::string& where) {
  std::string file = uri;
  if (file.rfind("file://", 0) == 0) file = file.substr(7);
  if (file.find("://") != std::string::npos)
    throw std::runtime_error(
        where + ": mesh '" + uri +
        "': only plain paths (relative to the URDF) and file:// are supported");
  std::filesystem::path path(file);
  if (path.is_relative()) path = urdf_folder / path;
  return path.lexically_normal().string();
}

Shape ToShape(const urdf::Geometry& geometry, const urdf::Pose& origin,
              const std::filesystem::path& urdf_folder, const std::string& where) {
  Shape shape;
  shape.X_LG = ToPose(origin);
  switch (geometry.type) {
    case urdf::Geometry::BOX: {
      const auto& box = static_cast<const urdf::Box&>(geometry);
      shape.geometry = Box{Eigen::Vector3d(box.dim.x, box.dim.y, box.dim.z)};
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& cylinder = static_cast<const urdf::Cylinder&>(geometry);
      shape.geometry = Cylinder{cylinder.radius, cylinder.length};
      break;
    }
    case urdf::Geometry::MESH: {
      const auto& mesh = static_cast<const urdf::Mesh&>(geometry);
      const std::string file = ResolveMeshFile(mesh.filename, urdf_folder, where);
      if (!std::filesystem::is_regular_file(file))
        throw std::runtime_error(where + ": mesh file '" + file + "' does not exist");
      Mesh read;
      read.file = file;
      read.scale = Eigen::Vector3d(mesh.scale.x, mesh.scale.y, mesh.scale.z);
      shape.geometry = read;
      break;
    }
    default:
      throw std::runtime_error(where + ": geometry type not supported (box, cylinder, mesh)");
  }
  return shape;
}

}  // namespace

ArticulatedObject ReadUrdf(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": URDF file does not exist or cannot be read");
  std::stringstream text;
  text << in.rdbuf();
  // urdfdom reports its parse errors through console_bridge on stderr; we only learn "failed".
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(text.str());
  if (!model) throw std::runtime_error(path + ": not a valid URDF document");
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();

  ArticulatedObject object;
  object.name = model->getName();
  const std::string root_name = model->getRoot() ? model->getRoot()->name : "";
  // urdfdom keeps links and joints in maps; sorting by name keeps the import deterministic.
  for (const auto& [name, link] : model->links_) {
    const std::string where = path + ": link '" + name + "'";
    Link out;
    out.name = name;
    if (link->inertial) {
      const urdf::Inertial& in_inertial = *link->inertial;
      const common::Pose X_LI = ToPose(in_inertial.origin);
      Eigen::Matrix3d I_I;
      I_I << in_inertial.ixx, in_inertial.ixy, in_inertial.ixz, in_inertial.ixy, in_inertial.iyy,
          in_inertial.iyz, in_inertial.ixz, in_inertial.iyz, in_inertial.izz;
      out.inertial.mass = in_inertial.mass;
      out.inertial.p_LoLcm_L = X_LI.p;
      out.inertial.I_Lcm_L = X_LI.R * I_I * X_LI.R.transpose();
    } else if (name != root_name) {
      throw std::runtime_error(where + " has no <inertial>; only the root link may omit it");
    }
    const bool use_collision = !link->collision_array.empty();
    if (use_collision) {
      for (const auto& collision : link->collision_array)
        if (collision->geometry)
          out.shapes.push_back(ToShape(*collision->geometry, collision->origin, folder, where));
    } else {
      for (const auto& visual : link->visual_array)
        if (visual->geometry)
          out.shapes.push_back(ToShape(*visual->geometry, visual->origin, folder, where));
    }
    object.links.push_back(std::move(out));
  }
  for (const auto& [name, joint] : model->joints_) {
    const std::string where = path + ": joint '" + name + "'";
    Joint out;
    out.name = name;
    out.parent = joint->parent_link_name;
    out.child = joint->child_link_name;
    out.X_PJ = ToPose(joint->parent_to_joint_origin_transform);
    out.axis_J = Eigen::Vector3d(joint->axis.x, joint->axis.y, joint->axis.z);
    if (out.axis_J.norm() > 0.0) out.axis_J.normalize();
    switch (joint->type) {
      case urdf::Joint::FIXED:
        out.type = common::JointType::kRigid;
        break;
      case urdf::Joint::CONTINUOUS:
        out.type = common::JointType::kRevolute;
        break;
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::PRISMATIC:
        out.type = joint->type == urdf::Joint::REVOLUTE ? common::JointType::kRevolute
                                                        : common::JointType::kPrismatic;
        if (!joint->limits) throw std::runtime_error(where + " needs <limit lower upper>");
        out.limits = common::JointLimits{joint->limits->lower, joint->limits->upper};
        break;
      default:
        throw std::runtime_error(where +
                                 ": type not supported (fixed, revolute, continuous, prismatic)");
    }
    if (joint->dynamics) {
      out.friction.kinetic = joint->dynamics->friction;
      out.friction.stiction = joint->dynamics->friction;
      out.friction.damping = joint->dynamics->damping;
    }
    object.joints.push_back(std::move(out));
  }
  if (std::string error = Validate(object); !error.empty())
    throw std::runtime_error(path + ": " + error);
  return object;
}

}  // namespace ipsim::world
