# Parameters shared by impulse_planner and sim_puck (SI units, radians).
# The default object is an ice-hockey puck: solid-cylinder inertia on a ring-shaped contact.
/**:
  ros__parameters:
    frame_id: odom
    object:
      mass: 0.17               # kg
      radius: 0.038            # m (barbell: radius of the end discs)
      inertia: 0.0             # kg m^2; 0 = uniform solid disc, M R^2 / 2
      support: ring            # ring | disc | annulus | barbell | polygon
      support_inner_radius: 0.0  # m, annulus only
      length: 0.12             # m, barbell rod between the two masses
      mass_ratio: 0.5          # barbell: share of the mass at the +x end
      vertices: [-0.06, -0.02, 0.06, -0.02, 0.06, 0.02, -0.06, 0.02]  # polygon, body frame [m]
    surface:
      friction: 0.25           # Coulomb coefficient, object on surface (the planner's prior)
      gravity: 9.81            # m/s^2
    striker:
      friction: 0.3            # Coulomb coefficient, striker on rim (the planner's prior)
      restitution: 0.5         # (the planner's prior)
      max_speed: 3.0           # m/s; the sim refuses faster commands
      radius: 0.02             # m, the striker's head (a disc): its approach must be free
      reach: [0.0]             # polygon x0, y0, x1, y1, … [m] of reachable contacts; [0.0] = all
    table:                     # the playing surface inside its cushions (default: endless)
      bounds: [-1000.0, -1000.0, 1000.0, 1000.0]  # x_min, y_min, x_max, y_max [m]
      restitution: 0.8         # cushions
      friction: 0.2            # object on cushion
    scene:                     # contacts between objects (neighbours.names lists them; none here)
      restitution: 0.9
      friction: 0.1
      margin: 0.005            # m kept from cushions and neighbours by the swept error region
    goal:
      position_tolerance: 0.005  # m
      angle_tolerance: 0.05      # rad
    planner:
      max_strikes: 6
      rest_speed: 0.001        # m/s, physical floor of the rest test
      strike_timeout: 2.0      # s, wait for a strike to move the puck
      pose_timeout: 1.0        # s of puck/pose silence that fails a goal
      learn: true              # learn surface.friction, striker.restitution, striker.friction
      prior_sigma: 0.3         # prior standard deviation of the learnt log parameters
      confidence: 1.5          # sigmas of learnt and tracker uncertainty inside the bounds
      calibration_file: ''     # JSON of the learnt table; empty = off
      error:                   # the planner's belief about per-strike errors
        friction_spread: 0.0   # relative
        speed: 0.0             # relative
        direction: 0.0         # rad
        distribution: uniform  # uniform: half-widths | normal: standard deviations
    sim:
      rate: 200.0              # Hz, update rate
      publish_rate: 50.0       # Hz, puck/pose and puck/odom
      initial_x: 0.0           # read-only after start-up
      initial_y: 0.0
      initial_theta: 0.0
      time_scale: 1.0          # > 1 runs faster than real time (the planner reads it too)
      command_timeout: 0.5     # s, largest age or lead of a command stamp
      orientation_tolerance: 0.1  # rad, strike pose yaw against the contact normal
      noise:
        friction_spread: 0.0   # relative, uniform per strike
        speed: 0.0             # relative striker speed error
        direction: 0.0         # rad, striker direction error
        seed: 0                # seeds strike and tracker noise
      pose_noise:              # the camera tracker rehearsed on puck/pose (odom stays the truth)
        position: 0.0          # m, sigma per axis
        angle: 0.0             # rad, sigma
      pose_dropout: 0.0        # fraction of samples dropped
      pose_latency: 0.0        # s
      pose_outliers: 0.0       # fraction of samples 5 cm off
