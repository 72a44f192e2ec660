# Parameters of the homing pipeline: one section per stage, plus `world`, which every stage
# that simulates shares. Paper values name their section or equation; values the paper
# leaves open are marked "ours" (README, "Choices where the paper is silent").
# Lengths in metres, angles in degrees, wheel speeds in rad/s.

world:
  arena:
    size: [1.15, 1.0]              # paper section V: 1.15 x 1 m
    wall_height: 0.2               # ours
    wall_thickness: 0.02           # ours
    texture_px_per_m: 512          # ours: texture resolution
    texture_seed: 7                # ours
    floor: {pattern: tiles, colours: [[0.62, 0.60, 0.55], [0.35, 0.33, 0.30]], scale: 1.0}
    walls:                         # ours: one pattern per wall, two hues each
      south: {pattern: stripes, colours: [[0.80, 0.20, 0.15], [0.95, 0.60, 0.20]], scale: 0.8}
      east: {pattern: checker, colours: [[0.15, 0.55, 0.25], [0.55, 0.80, 0.45]], scale: 0.7}
      north: {pattern: waves, colours: [[0.45, 0.30, 0.20], [0.90, 0.85, 0.65]], scale: 0.9}
      west: {pattern: blobs, colours: [[0.45, 0.20, 0.55], [0.95, 0.85, 0.25]], scale: 1.0}
  objects:                         # paper section V, Fig. 4: a cone, a ball and a TV near home
    cone: {x: 1.02, y: 0.80, radius: 0.035, height: 0.10, colours: [[0.95, 0.45, 0.05], [0.95, 0.95, 0.95]]}
    ball: {x: 0.86, y: 0.90, radius: 0.03, colours: [[0.10, 0.30, 0.85], [0.60, 0.85, 0.95]]}
    tv: {x: 0.93, y: 0.975, yaw_deg: -90, width: 0.16, depth: 0.04, height: 0.11, elevation: 0.02, picture_seed: 3}
  light:
    ambient: [0.45, 0.45, 0.45]
    direction: [0.3, 0.4, -1.0]
    colour: [0.6, 0.6, 0.6]
  robot:                           # Khepera II (section V): 70 mm across, 30 mm tall
    diameter: 0.070
    height: 0.030
    wheel_radius: 0.0075           # Webots Khepera model
    axle: 0.052                    # Webots Khepera model
  camera:                          # ours: the paper gives neither size nor field of view
    width: 160
    height: 120
    hfov_deg: 60.0
    mount_height: 0.04
    mount_forward: 0.02
  actions:                         # section IV-D: fixed pairs of low wheel speeds (values ours)
    wheel_speeds:                  # [left, right] in rad/s
      Left_Forward: [1.0, 4.0]
      Right_Forward: [4.0, 1.0]
      Go_Forward: [4.0, 4.0]
    control_period: 0.5            # ours: seconds each action is held
    physics_timestep: 0.02         # ours: PhysX step, 25 per control period
  home: {x: 0.85, y: 0.72, yaw_deg: 45.0}       # ours: the home point the stored views face
  start: {x: 0.20, y: 0.25, yaw_deg: -135.0}    # ours: training start, home not in view (section V)
  max_episode_steps: 1000          # ours: step limit that truncates an episode

snapshots:                         # section IV-B: m stored views, same distance, different angles
  m: 3                             # section V: m = 3
  distance: 0.12                   # ours: distance from the home point
  angles_deg: [-30.0, 0.0, 30.0]   # ours: around the home heading, each view facing home
