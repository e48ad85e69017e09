# The selector's regression: the robot's demonstration of drawer_estimate (same world, camera and action),
# then Algorithm 1 on the belief the estimator builds from it, with settings short enough for CI
# (N_model 2, 3 batches of 80), acting on the part put back where the estimator first saw it, and
# a* executed by the whole robot. The golden holds a*'s index and grasp type exactly.
name: drawer_select
seed: 11
description: The drawer demonstration of drawer_estimate, then the selector (batch BO, short settings) picks the next action on the belief it gave and the robot executes it.
world:
  object:
    name: drawer_cabinet
    pose: {xyz: [1.0, 0.0, 0.0], rpy_deg: [0, 0, 0]}   # front faces -x, towards the robot
    links:
      - name: cabinet                # frame: bottom centre of the front face, x into the cabinet
        mass: 20.0                   # kg
        shapes:
          - {box: {size: [0.45, 0.02, 0.80]}, origin: {xyz: [0.225, 0.24, 0.40]}}    # left side
          - {box: {size: [0.45, 0.02, 0.80]}, origin: {xyz: [0.225, -0.24, 0.40]}}   # right side
          - {box: {size: [0.45, 0.50, 0.02]}, origin: {xyz: [0.225, 0.0, 0.79]}}     # top
          - {box: {size: [0.45, 0.50, 0.02]}, origin: {xyz: [0.225, 0.0, 0.01]}}     # bottom
          - {box: {size: [0.02, 0.50, 0.80]}, origin: {xyz: [0.44, 0.0, 0.40]}}      # back
          - {box: {size: [0.45, 0.46, 0.02]}, origin: {xyz: [0.225, 0.0, 0.56]}}     # shelf
      - name: drawer                 # frame: centre of the drawer front's inner face
        mass: 2.0
        shapes:
          - {box: {size: [0.02, 0.46, 0.19]}, origin: {xyz: [-0.01, 0.0, 0.0]}}      # front
          - {box: {size: [0.40, 0.42, 0.01]}, origin: {xyz: [0.20, 0.0, -0.085]}}    # bottom
          - {box: {size: [0.40, 0.01, 0.15]}, origin: {xyz: [0.20, 0.205, -0.02]}}   # left
          - {box: {size: [0.40, 0.01, 0.15]}, origin: {xyz: [0.20, -0.205, -0.02]}}  # right
          - {box: {size: [0.01, 0.42, 0.15]}, origin: {xyz: [0.395, 0.0, -0.02]}}    # back
          - {cylinder: {radius: 0.01, length: 0.14}, origin: {xyz: [-0.06, 0.0, 0.0], rpy_deg: [90, 0, 0]}}    # bar
          - {cylinder: {radius: 0.006, length: 0.04}, origin: {xyz: [-0.04, 0.06, 0.0], rpy_deg: [0, 90, 0]}}  # post
          - {cylinder: {radius: 0.006, length: 0.04}, origin: {xyz: [-0.04, -0.06, 0.0], rpy_deg: [0, 90, 0]}} # post
    joints:
      - name: drawer_slide
        type: prismatic
        parent: cabinet
        child: drawer
        origin: {xyz: [0.0, 0.0, 0.675]}
        axis: [-1, 0, 0]             # out of the cabinet
        limits: {lower: 0.0, upper: 0.35}   # m
        friction: {stiction: 2.9, kinetic: 1.0, damping: 0.0}   # N, N, N s/m
  robot:
    arm_urdf: robots/wam7.urdf         # Barrett WAM, 7 DoF (libbarrett DH and inertias)
    base_pose: {xyz: [0.1, -0.2, 0.4]} # beside the cabinet's axis, below the handle
    q0: [0.0, 0.6, 0.0, 1.6, 0.0, -0.6, 0.0]   # rad
    ft_sensor: {}                      # the wrist wrench through the ATI Gamma model (offset, noise, counts)
    hand_mount: {xyz: [0.0, 0.0, 0.063]}       # F/T sensor (33 mm) + palm (30 mm) on the flange
  camera:                              # an Asus-Xtion-like RGB-D camera
    pose: {xyz: [0.1, 0.75, 1.25], rotation: [[-0.6616216370868463, -0.3939727856304223, 0.6379986312846814], [-0.7498378553650926, 0.3476230461444902, -0.5629399687806012], [0.0, -0.8508487891346095, -0.5254106375285611]]}   # front left, above, looking at the drawer
    intrinsics: {width: 640, height: 480, fx: 525, fy: 525, cx: 319.5, cy: 239.5}
    noise: {enabled: true}           # structured-light depth noise, defaults of sensors/depth_noise.h
action:
  joint: drawer_slide
  grasp:
    type: hook                         # fingers over and behind the bar
    bar_center: [0.94, 0.0, 0.675]     # m, world (the drawer's bar handle at q = 0)
    bar_axis: [0, 1, 0]
    approach: [1, 0, 0]                # into the cabinet
    bar_radius: 0.01
  timing: {reach: 0.3, close: 0.3, move: 1.2, hold: 0.1, pressure: 1.0}   # s, s, s, s, [0, 1]
  command_period: 0.002                # set points at the arm's 500 Hz: the wrist wrench at its rate
  transfer_time: 1.0                   # s from the arm's start pose to the pre-grasp pose
simulation:
  gravity: [0, 0, -9.81]             # m/s^2
  report_interval: 0.02
select:
  sampler: bo
  models: 2
  batches: 3
  batch_size: 80
  from_first_observation: true         # the robot starts where the part was first seen
  execute: true                        # a* by the whole robot, its dq in summary.json
