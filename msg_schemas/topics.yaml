# Topic contract of impulse_ros (machine-readable; test/test_contract.py holds the nodes to it).
# Names are relative (namespaces apply).  Frames: world = parameter frame_id (default odom, REP-105).
# QoS for every topic: reliable, volatile, keep_last depth 10 (the rclpy default profile).
qos_default: {reliability: reliable, durability: volatile, history: keep_last, depth: 10}
topics:
  puck/pose:
    type: geometry_msgs/msg/Pose2D
    publishers: [sim_puck]
    subscribers: [impulse_planner]
    frame: world
    units: {x: m, y: m, theta: rad}
    semantics: current configuration of the object's centre and yaw; published at sim.publish_rate.
  puck/odom:
    type: nav_msgs/msg/Odometry
    publishers: [sim_puck]
    subscribers: []
    frame: world (header.frame_id), child_frame_id puck
    units: {pose: m and quaternion, twist.linear: m/s in the puck frame, twist.angular.z: rad/s}
    semantics: full state; the twist is expressed in the child frame as nav_msgs/Odometry defines.
  goal_pose:
    type: geometry_msgs/msg/Pose2D
    publishers: []
    subscribers: [impulse_planner]
    frame: world
    units: {x: m, y: m, theta: rad}
    semantics: desired rest configuration of the puck; a new goal (for any object) preempts the current one.
  striker/strike_pose:
    type: geometry_msgs/msg/PoseStamped
    publishers: [impulse_planner]
    subscribers: [sim_puck]
    frame: world
    units: {position: m, orientation: yaw quaternion}
    semantics: contact point on the rim (position) and approach heading = yaw of the inward contact normal; header.stamp = planned impact time, equal to the matching cmd_vel stamp.
  striker/cmd_vel:
    type: geometry_msgs/msg/TwistStamped
    publishers: [impulse_planner]
    subscribers: [sim_puck]
    frame: world
    units: {twist.linear: m/s}
    semantics: striker velocity at impact; never above striker.max_speed; same header.stamp as its strike pose.
  neighbours/<name>/pose:
    type: geometry_msgs/msg/Pose2D
    publishers: [sim_puck]
    subscribers: [impulse_planner]
    frame: world
    units: {x: m, y: m, theta: rad}
    semantics: >-
      one topic per name in neighbours.names (none by default): where that other object on the
      table is, through the same tracker model as puck/pose; the planner keeps its strikes clear
      of it.
  neighbours/<name>/odom:
    type: nav_msgs/msg/Odometry
    publishers: [sim_puck]
    subscribers: []
    frame: world (header.frame_id), child_frame_id <name>
    units: {pose: m and quaternion, twist.linear: m/s in the object's frame, twist.angular.z: rad/s}
    semantics: the neighbour's full state, as puck/odom is the puck's (it moves only when struck by another object).
  neighbours/<name>/goal_pose:
    type: geometry_msgs/msg/Pose2D
    publishers: []
    subscribers: [impulse_planner]
    frame: world
    units: {x: m, y: m, theta: rad}
    semantics: >-
      desired rest configuration of that neighbour; one goal at a time over the whole table: a
      new goal for any object (goal_pose included) preempts the running one, and each goal's
      status names its object (key "object").
  neighbours/<name>/set_pose:
    type: geometry_msgs/msg/Pose2D
    publishers: []
    subscribers: [sim_puck]
    frame: world
    units: {x: m, y: m, theta: rad}
    semantics: teleport that neighbour and bring it to rest.
  sim/set_pose:
    type: geometry_msgs/msg/Pose2D
    publishers: []
    subscribers: [sim_puck]
    frame: world
    units: {x: m, y: m, theta: rad}
    semantics: teleport the puck and bring it to rest.
  diagnostics:
    type: diagnostic_msgs/msg/DiagnosticArray
    publishers: [impulse_planner, sim_puck]
    subscribers: [impulse_planner]
    frame: none
    units: {values: SI strings}
    semantics: >-
      impulse_planner: one DiagnosticStatus per goal and state change, name "impulse_planner: goal",
      message = state (planning | striking | sliding | succeeded | failed | rejected | preempted);
      values goal_id (unique across planner restarts), object (puck, or the neighbour's name),
      state, strike, reason, goal_*, pose_*,
      position_error [m], angle_error [rad], v0 [m/s], omega0 [rad/s], rotation_branch [rad],
      predicted_x|y|theta, striker_speed [m/s], error_bound_position [m], error_bound_angle [rad],
      performability_single (no|maybe|yes), performability_multi, strikes_bound; and after every
      learnt strike "impulse_planner: model" with surface.friction, striker.restitution,
      striker.friction, each with a _sigma twin, updates, rejected and rejected_<reason> (observations
      not learnt from: uninformative | moved_nothing | bump | innovation | inconsistent |
      out_of_range | model_failed); the planner reads the "<driver>: commands" statuses to learn, by
      last_refused_stamp, that the strike it sent was refused.  sim_puck: "sim_puck: commands"
      after every command, at once, message = "refused (<reason>): <text>" for a refusal (or
      accepted), values accepted, refused, refused_<reason> (speed | stale | future | replay |
      frame | orientation | unpaired | malformed | flood | physics), last_refusal (the latest
      refusal's reason, '' before any) and last_refused_stamp (that command's header.stamp in
      integer ns, '' when unknown).  One command is one refusal: a refused half takes the other
      half of its stamp with it, uncounted.
  markers:
    type: visualization_msgs/msg/MarkerArray
    publishers: [impulse_planner]
    subscribers: []
    frame: world
    units: {positions: m, scale: m}
    semantics: >-
      RViz view at 10 Hz while subscribed, namespace impulse_ros: id 0 puck (its outline, LINE_STRIP
      at its pose), id 1 goal (translucent outline), and while a strike is under way id 2 contact
      point (SPHERE), id 3 striker velocity (ARROW ending at the contact, 0.1 s of travel), id 4
      predicted path to rest (LINE_STRIP); ids 2–4 are deleted otherwise.  With a table, id 5 its
      cushions (LINE_STRIP); with a striker reach, id 6 its polygon; ids 100 + k the neighbours'
      outlines (k in name order, the name as text).
