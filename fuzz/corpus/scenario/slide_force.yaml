name: slide
seed: 7
world:
  object:
    links:
      - name: base
        mass: 1.0
      - name: slider
        mass: 2.0
        shapes:
          - {box: {size: [0.1, 0.1, 0.1]}, origin: {xyz: [0, 0, 0.05], rpy_deg: [0, 0, 90]}}
    joints:
      - name: x
        type: prismatic
        parent: base
        child: slider
        axis: [1, 0, 0]
        limits: {lower: 0.0, upper: 0.4, stop_stiffness: 1e5, stop_dissipation: 1}
        friction: {stiction: 2.0, kinetic: 1.0, damping: 0.1}
        q0: 0.1
interaction:
  - type: force
    link: slider
    point: [0, 0, 0.05]
    direction: [1, 0, 0]
    profile: {times: [0, 1], values: [0, 5]}
simulation:
  gravity: [0, 0, -9.81]
  report_interval: 0.01
  duration: 0.5
  integrator: {type: rk-merson, accuracy: 1e-4, max_step: 0.01, max_steps: 100000}
outputs: {timeseries: true, report: false}
golden: {dir: ../golden/slide, atol: 1e-6, rtol: 1e-4}
