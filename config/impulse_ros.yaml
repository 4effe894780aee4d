# Parameters shared by impulse_planner and sim_puck (SI units, radians).
# The default object is an ice-hockey puck: solid-cylinder inertia on a ring-shaped contact.
/**:
  ros__parameters:
    frame_id: odom
    object:
      mass: 0.17               # kg
      radius: 0.038            # m
      inertia: 0.0             # kg m^2; 0 = uniform solid disc, M R^2 / 2
      support: ring            # ring | disc | annulus
      support_inner_radius: 0.0  # m, annulus only
    surface:
      friction: 0.25           # Coulomb coefficient, object on surface
      gravity: 9.81            # m/s^2
    striker:
      friction: 0.3            # Coulomb coefficient, striker on rim
      restitution: 0.5
      max_speed: 3.0           # m/s
    goal:
      position_tolerance: 0.005  # m
      angle_tolerance: 0.05      # rad
    planner:
      max_strikes: 6
      rest_speed: 0.001        # m/s, observed speed that counts as rest
      strike_timeout: 2.0      # s, wait for a strike to move the puck
      error:                   # the planner's belief about errors (bounds, verdicts, approach strikes)
        friction_spread: 0.0   # relative
        speed: 0.0             # relative
        direction: 0.0         # rad
    sim:
      rate: 200.0              # Hz, integration/update rate
      publish_rate: 50.0       # Hz, puck/pose and puck/odom
      initial_x: 0.0
      initial_y: 0.0
      initial_theta: 0.0
      time_scale: 1.0          # > 1 runs faster than real time
      noise:
        friction_spread: 0.0   # relative, uniform per strike
        speed: 0.0             # relative striker speed error
        direction: 0.0         # rad, striker direction error
        seed: 0
