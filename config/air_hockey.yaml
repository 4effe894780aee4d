# An air-hockey table (1.96 x 1.04 m inside its cushions) holding the puck and three neighbours.
# Layered over the shipped parameters: --params-file impulse_ros.yaml --params-file air_hockey.yaml
# (what `scripts/demo --scene` does).  SI units, radians; the puck starts at the origin.
/**:
  ros__parameters:
    object:
      radius: 0.03165          # m, an air-hockey puck (63.3 mm)
      mass: 0.03               # kg
    table:
      bounds: [-0.98, -0.52, 0.98, 0.52]  # x_min, y_min, x_max, y_max [m]
      restitution: 0.8
      friction: 0.2
    neighbours:
      names: [ring, post, box]
      ring:                    # a second puck
        support: ring
        radius: 0.03165
        mass: 0.03
        initial_x: 0.3
        initial_y: 0.0
      post:                    # a small solid disc
        support: disc
        radius: 0.02
        mass: 0.05
        initial_x: -0.25
        initial_y: 0.2
      box:                     # a 12 x 4 cm block (the shipped vertices)
        support: polygon
        mass: 0.2
        vertices: [-0.06, -0.02, 0.06, -0.02, 0.06, 0.02, -0.06, 0.02]
        initial_x: 0.2
        initial_y: -0.3
        initial_theta: 0.3
