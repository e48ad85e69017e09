# The selector's regression: the robot's demonstration of door_estimate (same world, camera and action),
# then Algorithm 1 on the belief the estimator builds from it, with settings short enough for CI
# (N_model 2, 3 batches of 40), acting on the part put back where the estimator first saw it, and
# a* executed by the whole robot. The golden holds a*'s index and grasp type exactly.
name: door_select
seed: 12
description: The door demonstration of door_estimate, then the selector (batch BO, short settings) picks the next action on the belief it gave and the robot executes it.
world:
  object:
    name: door_cabinet
    pose: {xyz: [1.0, 0.0, 0.0]}
    links:
      - name: cabinet
        mass: 20.0
        shapes:
          - {box: {size: [0.45, 0.02, 0.80]}, origin: {xyz: [0.225, 0.24, 0.40]}}
          - {box: {size: [0.45, 0.02, 0.80]}, origin: {xyz: [0.225, -0.24, 0.40]}}
          - {box: {size: [0.45, 0.50, 0.02]}, origin: {xyz: [0.225, 0.0, 0.79]}}
          - {box: {size: [0.45, 0.50, 0.02]}, origin: {xyz: [0.225, 0.0, 0.01]}}
          - {box: {size: [0.02, 0.50, 0.80]}, origin: {xyz: [0.44, 0.0, 0.40]}}
      - name: door                   # frame: on the hinge axis, at mid-height
        mass: 3.0
        shapes:
          - {box: {size: [0.02, 0.48, 0.76]}, origin: {xyz: [-0.01, -0.24, 0.0]}}    # leaf
          - {cylinder: {radius: 0.01, length: 0.14}, origin: {xyz: [-0.05, -0.42, 0.0]}}  # bar
          - {cylinder: {radius: 0.006, length: 0.03}, origin: {xyz: [-0.035, -0.42, 0.06], rpy_deg: [0, 90, 0]}}
          - {cylinder: {radius: 0.006, length: 0.03}, origin: {xyz: [-0.035, -0.42, -0.06], rpy_deg: [0, 90, 0]}}
    joints:
      - name: door_hinge
        type: revolute
        parent: cabinet
        child: door
        origin: {xyz: [0.0, 0.25, 0.40]}
        axis: [0, 0, -1]             # positive angle opens the door outwards
        limits: {lower: 0.0, upper: 2.0, stop_stiffness: 500.0, stop_dissipation: 5.0}   # rad
        friction: {stiction: 0.4, kinetic: 0.15, damping: 0.05}   # N m, N m, N m s/rad
  robot:
    arm_urdf: robots/wam7.urdf         # Barrett WAM, 7 DoF (libbarrett DH and inertias)
    base_pose: {xyz: [0.1, 0.2, 0.4]}  # on the hinge side, below the handle
    q0: [0.0, 0.6, 0.0, 1.6, 0.0, -0.6, 0.0]   # rad
    ft_sensor: {}                      # the wrist wrench through the ATI Gamma model (offset, noise, counts)
    hand_mount: {xyz: [0.0, 0.0, 0.063]}       # F/T sensor (33 mm) + palm (30 mm) on the flange
  camera:                              # an Asus-Xtion-like RGB-D camera
    pose: {xyz: [-0.25, 0.75, 1.3], rotation: [[-0.5633368246415097, -0.4446140822365632, 0.6963978316162103], [-0.8262273428075476, 0.30314596516129305, -0.4748167033746888], [0.0, -0.8428646639190462, -0.5381255971579807]]}   # front left, above, looking at the door
    intrinsics: {width: 640, height: 480, fx: 525, fy: 525, cx: 319.5, cy: 239.5}
    noise: {enabled: true}           # structured-light depth noise, defaults of sensors/depth_noise.h
action:
  joint: door_hinge
  observed_range: [0.0, 1.0]           # rad, as far as the demonstration opened it
  grasp:
    type: hook
    bar_center: [0.95, -0.17, 0.4]     # the door's bar handle at q = 0
    bar_axis: [0, 0, -1]               # fingers point towards the hinge
    approach: [1, 0, 0]
    bar_radius: 0.01
  timing: {reach: 0.3, close: 0.3, move: 1.5, hold: 0.1, pressure: 1.0}   # s, s, s, s, [0, 1]
  command_period: 0.002                # set points at the arm's 500 Hz: the wrist wrench at its rate
  transfer_time: 1.0
simulation:
  report_interval: 0.02
select:
  sampler: bo
  models: 2
  batches: 3
  batch_size: 40
  from_first_observation: true         # the robot starts where the part was first seen
  execute: true                        # a* by the whole robot, its dq in summary.json
