name: hinge
description: a door on a hinge pulled by a spring along a path
world:
  object:
    name: door
    pose: {xyz: [1, 0, 0], rotation: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}
    links:
      - name: frame
        mass: 5.0
      - name: leaf
        mass: 3.0
        inertia: {ixx: 0.1, iyy: 0.1, izz: 0.05, ixy: 0.0}
        com: [0.2, 0, 0]
        shapes:
          - {cylinder: {radius: 0.01, length: 0.2}}
          - {mesh: {file: meshes/bar_handle.obj, scale: [1, 1, 1]}}
    joints:
      - name: hinge
        type: revolute
        parent: frame
        child: leaf
        origin: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
        axis: [0, 0, 1]
        limits: {lower: -1.5, upper: 1.5}
    friction:
      hinge: {kinetic: 0.5}
    q0:
      hinge: 0.2
interaction:
  - type: spring
    link: leaf
    point: [0.4, 0, 0]
    stiffness: 200
    damping: 5
    max_force: 30
    path: {times: [0, 0.5, 1], points: [[1.4, 0, 0], [1.4, 0.2, 0], [1.3, 0.4, 0]]}
simulation: {duration: 1.0, integrator: {type: cpodes}}
