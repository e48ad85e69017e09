#pragma once

/// @file
/// An RBO-Hand-2-like soft hand as a pseudo-rigid model, and its command trajectory.

#include <vector>

#include <Eigen/Core>

#include "common/name_value.h"
#include "world/articulated_object.h"
#include "world/scripted_interaction.h"

namespace ipsim::world {

/// Parameters of the soft hand. The hand frame H has its origin at the centre of the palm's
/// contact face, z_H out of that face (the approach direction), y_H along the fingers and x_H
/// across them. Fingers leave the palm's +y edge, the opposing thumb its -y edge; every finger is
/// a chain of capsule segments on pin joints about x_H whose bending torque follows the actuation
/// pressure, so that pressure curls all of them towards +z_H and they wrap around what lies in
/// front of the palm.
///
/// Sources: dimensions and mass follow the RBO Hand 2 (Deimel and Brock, IJRR 2016: PneuFlex
/// actuators about 9 cm long and 2 cm wide, a whole hand of about 180 g); the pseudo-rigid joint
/// stiffness, damping and full-pressure torque are those of the reference scene in
/// shared/notes/simulation-cost.md (0.5 N m/rad, 0.01 N m s/rad, 0.3 N m), which give a
/// free finger's equilibrium curl of 3 x 0.6 rad at full pressure, like a PneuFlex finger's.
/// Contact stiffness is Hertzian for silicone (E about 1 MPa) on wood with a 9 mm radius.
struct SoftHandDescription {
  Eigen::Vector3d palm_size = Eigen::Vector3d(0.09, 0.10, 0.03);  ///< x, y, z edges, metres.
  double palm_mass = 0.10;                                        ///< kg.
  int fingers = 3;                    ///< Fingers on the +y edge, spaced along x.
  double finger_spacing = 0.03;       ///< Metres between neighbouring fingers.
  int segments = 3;                   ///< Segments per finger and thumb.
  double segment_length = 0.03;       ///< Metres.
  double segment_radius = 0.009;      ///< Metres.
  double segment_mass = 0.01;         ///< kg.
  double joint_stiffness = 0.5;       ///< N m/rad, per pseudo-joint.
  double joint_damping = 0.01;        ///< N m s/rad.
  double full_pressure_torque = 0.6;  ///< Bending torque per joint at pressure 1, N m.
  double joint_lower = -0.3;  ///< Pseudo-joint range, rad (a finger bends backwards little).
  double joint_upper = 1.6;

  // Contact between the hand and the object (Hertz + Hunt-Crossley + regularized Coulomb).
  double contact_stiffness = 1.5e5;  ///< N / m^1.5.
  double contact_dissipation = 1.0;  ///< s/m.
  double contact_friction = 0.9;     ///< Coefficient, silicone on wood.
  /// m/s. Below it the friction force grows in proportion to the slip speed, so a contact held
  /// at a fraction f of mu N creeps at about f / sqrt(1 - f^2) times this: 1.2 mm/s at half the
  /// limit, 1.4 mm over a 1.2-s pull (0.02 m/s crept 14 mm and let grasps slip off).
  double friction_transition_velocity = 0.002;

  // The wrist: the palm follows its commanded pose through a spatial spring-damper where no arm
  // holds the hand; a command with the arm's impedance (HandCommand::wrist) replaces it, since a
  // WAM under joint impedance control is far softer at the hand than this spring.
  double drive_stiffness = 2000.0;           ///< N/m.
  double drive_damping = 60.0;               ///< N s/m.
  double drive_rotational_stiffness = 40.0;  ///< N m/rad.
  double drive_rotational_damping = 1.0;     ///< N m s/rad.

  /// Declares every field once, for the scenario reader and writer, the docs and Validate().
  template <typename Archive>
  void Serialize(Archive* a) {
    using common::Field;
    a->Visit(Field("palm_size", &palm_size)
                 .Unit("m")
                 .Positive()
                 .Doc("Palm edges along x_H (across the fingers), y_H (along them) and z_H "
                      "(thickness)."));
    a->Visit(Field("palm_mass", &palm_mass).Unit("kg").Positive().Doc("Mass of the palm."));
    a->Visit(Field("fingers", &fingers)
                 .AtLeast(1)
                 .Doc("Fingers on the palm's +y edge, spaced along x; one thumb opposes them."));
    a->Visit(Field("finger_spacing", &finger_spacing)
                 .Unit("m")
                 .NonNegative()
                 .Doc("Distance between neighbouring fingers."));
    a->Visit(Field("segments", &segments).AtLeast(1).Doc("Capsule segments per finger and thumb."));
    a->Visit(Field("segment_length", &segment_length)
                 .Unit("m")
                 .Positive()
                 .Doc("Length of one segment (PneuFlex actuators are about 9 cm long)."));
    a->Visit(Field("segment_radius", &segment_radius)
                 .Unit("m")
                 .Positive()
                 .Doc("Radius of a segment's capsule (about 2 cm wide actuators)."));
    a->Visit(Field("segment_mass", &segment_mass).Unit("kg").Positive().Doc("Mass of a segment."));
    a->Visit(Field("joint_stiffness", &joint_stiffness)
                 .Unit("N m/rad")
                 .Positive()
                 .Doc("Stiffness of each pseudo-rigid joint."));
    a->Visit(Field("joint_damping", &joint_damping)
                 .Unit("N m s/rad")
                 .NonNegative()
                 .Doc("Damping of each pseudo-rigid joint."));
    a->Visit(Field("full_pressure_torque", &full_pressure_torque)
                 .Unit("N m")
                 .NonNegative()
                 .Doc("Bending torque per joint at actuation pressure 1."));
    a->Visit(Field("joint_lower", &joint_lower)
                 .Unit("rad")
                 .Doc("Lower end of a pseudo-joint's range (a finger bends backwards little)."));
    a->Visit(
        Field("joint_upper", &joint_upper).Unit("rad").Doc("Upper end of a pseudo-joint's range."));
    a->Check(
        "joint_lower", [this] { return joint_lower < joint_upper; }, "must lie below joint_upper");
    a->Visit(
        Field("contact_stiffness", &contact_stiffness)
            .Unit("N/m^1.5")
            .Positive()
            .Doc("Hertzian contact stiffness between the hand and the object (silicone on wood)."));
    a->Visit(Field("contact_dissipation", &contact_dissipation)
                 .Unit("s/m")
                 .NonNegative()
                 .Doc("Hunt-Crossley dissipation of that contact."));
    a->Visit(Field("contact_friction", &contact_friction)
                 .NonNegative()
                 .Doc("Coulomb friction coefficient of that contact."));
    a->Visit(Field("friction_transition_velocity", &friction_transition_velocity)
                 .Unit("m/s")
                 .Positive()
                 .Doc("Slip speed below which the regularized friction is proportional to it."));
    a->Visit(Field("drive_stiffness", &drive_stiffness)
                 .Unit("N/m")
                 .Positive()
                 .Doc("Translational stiffness of the wrist spring that makes the palm follow its "
                      "command."));
    a->Visit(Field("drive_damping", &drive_damping)
                 .Unit("N s/m")
                 .NonNegative()
                 .Doc("Translational damping of that spring."));
    a->Visit(Field("drive_rotational_stiffness", &drive_rotational_stiffness)
                 .Unit("N m/rad")
                 .Positive()
                 .Doc("Rotational stiffness of that spring."));
    a->Visit(Field("drive_rotational_damping", &drive_rotational_damping)
                 .Unit("N m s/rad")
                 .NonNegative()
                 .Doc("Rotational damping of that spring."));
  }
};

/// Checks the description against its field declarations (Serialize); returns "" or a message
/// naming the first bad field, e.g. "segment_length: must be positive (0)".
std::string Validate(const SoftHandDescription& hand);

/// A Cartesian impedance that holds the palm on its commanded pose: the wrench on the palm about
/// the hand origin, world frame, angular first, is K e + D (V_T - V_P), where e stacks the
/// rotation error (angle times axis of R_WT R_WP^T) over the position error p_T - p_P, and V_T,
/// V_P are the commanded and the palm's spatial velocities (angular first). K and D are
/// symmetric positive semi-definite.
struct WristImpedance {
  Eigen::Matrix<double, 6, 6> stiffness = Eigen::Matrix<double, 6, 6>::Zero();  ///< K.
  Eigen::Matrix<double, 6, 6> damping = Eigen::Matrix<double, 6, 6>::Zero();    ///< D.
};

/// The hand description's own wrist spring-damper as an impedance (isotropic in rotation and in
/// translation, uncoupled).
WristImpedance IsotropicWristImpedance(const SoftHandDescription& hand);

/// What the hand is told to do over time: the commanded hand pose X_WH (piecewise linear in
/// position, spherical-linear in rotation between knots, held outside them) and the actuation
/// pressure in [0, 1] (piecewise linear).
struct HandCommand {
  std::vector<double> times;       ///< Strictly increasing, seconds.
  std::vector<common::Pose> X_WH;  ///< One pose per time.
  Profile pressure;
  /// The impedance of the arm that holds the hand, at each pose (linear between knots, held
  /// outside them): a robot arm's compliance at the hand changes with its configuration. An arm
  /// also carries the hand's weight (its controller's gravity compensation does), so a command
  /// with `wrist` set has the palm carry the weight of the whole hand. Empty: the hand
  /// description's own wrist spring holds the palm, and no weight is carried.
  std::vector<WristImpedance> wrist;

  /// Whether an arm holds the hand (`wrist` is set).
  bool ArmHeld() const { return !wrist.empty(); }
  /// The impedance holding the palm at time t: `wrist` interpolated, or the hand's own spring.
  WristImpedance WristAt(double t, const SoftHandDescription& hand) const;

  /// The commanded pose at time t, and its spatial velocity (angular w_WH, linear v_WH).
  void At(double t, common::Pose* X_WH_t, Eigen::Vector3d* w_WH, Eigen::Vector3d* v_WH) const;

  /// The commanded poses from time `from` on, `interval` seconds apart, the command's end
  /// included (only it when `from` is past the end).
  std::vector<common::Pose> PosesFrom(double from, double interval) const;
};

/// Checks a command: at least one pose, one per time, times strictly increasing, and no wrist
/// impedance or one finite impedance per pose. Returns "" or what is wrong.
std::string ValidateCommand(const HandCommand& command);

}  // namespace ipsim::world
