# A person's demonstration, as the paper's runs begin: the two-joint cabinet (drawer above door)
# opened one joint after the other by scripted springs (a hand pulling through a compliant wrist),
# watched by the robot's RGB-D camera. The robot stays out of the scene. `ipsim estimate` on this
# scenario finds both joints from the frames alone.
name: cabinet_demo
seed: 11
description: Two-joint cabinet demonstration; drawer pulled 0.25 m, then door swung 1 rad, watched by the camera.
world:
  object:
    urdf: cabinet.urdf
    pose: {xyz: [1.0, 0.0, 0.0]}
    friction:                        # by joint name: N / N m, N s/m / N m s/rad
      drawer_slide: {stiction: 2.9, kinetic: 1.0}
      door_hinge: {stiction: 0.4, kinetic: 0.15, damping: 0.05}
  camera:                            # an Asus-Xtion-like RGB-D camera, front left and above
    pose: {xyz: [0.0, 0.6, 1.25], rotation: [[-0.5339929913879817, -0.490383180646253, 0.688749461914693], [-0.8454889030309711, 0.3097156930397387, -0.4349996601566482], [0.0, -0.8146167967972294, -0.579999546875531]]}
    intrinsics: {width: 640, height: 480, fx: 525, fy: 525, cx: 319.5, cy: 239.5}
    noise: {enabled: true}
interaction:
  - type: spring                     # the drawer's bar handle pulled 0.25 m out
    link: drawer
    point: [-0.06, 0.0, 0.0]
    stiffness: 400.0
    damping: 5.0
    path:
      times: [0.0, 0.3, 1.6, 5.0]
      points: [[0.94, 0.0, 0.675], [0.94, 0.0, 0.675], [0.69, 0.0, 0.675], [0.69, 0.0, 0.675]]
  - type: spring                     # then the door's handle led along its arc to 1 rad
    link: door
    point: [-0.05, -0.42, 0.1]
    stiffness: 200.0
    damping: 5.0
    path:
      times: [0.0, 2.0, 2.4, 2.8, 3.2, 3.6, 5.0]
      points: [[0.95, -0.17, 0.38], [0.95, -0.17, 0.38], [0.8477, -0.1445, 0.38],
               [0.7547, -0.0946, 0.38], [0.6771, -0.0232, 0.38], [0.6196, 0.0652, 0.38],
               [0.6196, 0.0652, 0.38]]
simulation:
  report_interval: 0.01              # s between samples of timeseries.csv
  duration: 4.5
outputs:
  frame_rate: 5                      # RGB-D frames per second written to frames/
