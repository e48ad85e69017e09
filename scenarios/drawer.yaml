# A drawer in a cabinet, pulled open at its handle through a compliant spring, as a person's
# demonstration would. Stiction and kinetic friction are the paper's dynamometer values for its
# drawer (2.9 N and 1.0 N, section IV).
name: drawer
seed: 1
description: Drawer (prismatic, 2 kg) pulled 0.3 m at its bar handle through a 400 N/m spring.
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
interaction:
  - type: spring                     # a hand pulling through a compliant wrist
    link: drawer
    point: [-0.06, 0.0, 0.0]         # the bar handle, drawer frame, m
    stiffness: 400.0                 # N/m
    damping: 5.0                     # N s/m
    path:                            # anchor in the world: wait, pull 0.3 m in 2 s, hold
      times: [0.0, 0.3, 2.3, 3.0]
      points: [[0.94, 0.0, 0.675], [0.94, 0.0, 0.675], [0.64, 0.0, 0.675], [0.64, 0.0, 0.675]]
simulation:
  gravity: [0, 0, -9.81]             # m/s^2
  report_interval: 0.01              # s between samples of timeseries.csv
  duration: 3.0                      # s
  integrator: {type: rk-merson, accuracy: 1.0e-6, max_step: 0.01}
outputs:
  timeseries: true
  report: true
golden:
  dir: ../golden/drawer
  atol: 1.0e-9
  rtol: 1.0e-6
