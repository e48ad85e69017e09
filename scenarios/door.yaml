# A cabinet door swung open at its handle by a spring pulled along the handle's arc.
name: door
seed: 2
description: Cabinet door (revolute, 3 kg) swung 1.2 rad at its handle through a 300 N/m spring.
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
interaction:
  - type: spring
    link: door
    point: [-0.05, -0.42, 0.0]       # the handle bar, door frame, m
    stiffness: 300.0
    damping: 3.0
    path:                            # the handle's arc, 0.2 rad per waypoint, after 0.3 s
      times: [0.0, 0.3, 0.7, 1.1, 1.5, 1.9, 2.3, 2.7, 3.5]
      points:
        - [0.95, -0.17, 0.4]
        - [0.95, -0.17, 0.4]
        - [0.8676, -0.1517, 0.4]
        - [0.7904, -0.1174, 0.4]
        - [0.7216, -0.0684, 0.4]
        - [0.6639, -0.0067, 0.4]
        - [0.6196, 0.0651, 0.4]
        - [0.5904, 0.1444, 0.4]
        - [0.5904, 0.1444, 0.4]
simulation:
  report_interval: 0.01              # s between samples of timeseries.csv
  duration: 3.5
