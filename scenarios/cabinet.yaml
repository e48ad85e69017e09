# The default scenario: a cabinet with a drawer above a door, loaded from a URDF file, with the
# joints' friction given here by joint name. The drawer is pulled open through a spring, then the
# door is pushed open at its handle.
name: cabinet
seed: 3
description: Two-joint cabinet (URDF); drawer pulled 0.25 m, then door pushed at its handle.
world:
  object:
    urdf: cabinet.urdf
    pose: {xyz: [1.0, 0.0, 0.0]}
    friction:                        # by joint name: N / N m, N s/m / N m s/rad
      drawer_slide: {stiction: 2.9, kinetic: 1.0}
      door_hinge: {stiction: 0.4, kinetic: 0.15, damping: 0.05}
interaction:
  - type: spring
    link: drawer
    point: [-0.06, 0.0, 0.0]
    stiffness: 400.0
    damping: 5.0
    path:
      times: [0.0, 0.2, 1.5, 4.0]
      points: [[0.94, 0.0, 0.675], [0.94, 0.0, 0.675], [0.69, 0.0, 0.675], [0.69, 0.0, 0.675]]
  - type: force                      # a push at the door handle along -x (out of the cabinet)
    link: door
    point: [-0.05, -0.42, 0.1]
    direction: [-1, 0, 0]
    profile:                         # N over s: ramp up, hold, release
      times: [0.0, 1.5, 1.8, 2.4, 2.5]
      values: [0.0, 0.0, 1.3, 1.3, 0.0]
simulation:
  report_interval: 0.01              # s between samples of timeseries.csv
  duration: 4.0
