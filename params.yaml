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
    free_turning: true             # ours: walls slow the body's sliding, not its turning (the wheels
                                   #   set the heading); false: friction also resists turns (docs/notebook.md)
  camera:                          # ours: the paper gives neither size nor field of view
    width: 160
    height: 120
    hfov_deg: 60.0
    mount_height: 0.04
    mount_forward: 0.02
    shader: minimal_one_pass       # ours: SAPIEN's minimal shader (same frames as 'default' bar edge
                                   #   pixels, in half its render time), drawn in one pass: the
                                   #   same frames bit for bit, 0.5 ms less a picture (README, "Speed")
  actions:                         # section IV-D: fixed pairs of low wheel speeds (values ours)
    wheel_speeds:                  # [left, right] in rad/s
      Left_Forward: [1.0, 4.0]     # turns 12.4 deg while moving 9.4 mm
      Right_Forward: [4.0, 1.0]
      Go_Forward: [4.0, 4.0]
      Turn_Left: [-1.5, 1.5]       # ours: turns on the spot, 12.4 deg a step as the arcs turn; a
      Turn_Right: [1.5, -1.5]      #   configuration acts with those `actions` lists (below)
    control_period: 0.5            # ours: seconds each action is held
    physics_timestep: 0.05         # ours: PhysX step, 10 per control period
  home: {x: 0.85, y: 0.72, yaw_deg: 45.0}       # ours: the home point the stored views face
  start: {x: 0.20, y: 0.25, yaw_deg: -135.0}    # ours: training start, home not in view (section V)
  max_episode_steps: 1000          # ours: step limit that truncates an episode
  contact_friction: 0.3            # ours (PhysX's default): robot against walls and objects; it
                                   #   slows sliding along them (0: the robot slid along the walls
                                   #   for whole episodes and learned worse: docs/notebook.md)

snapshots:                         # section IV-B: m stored views, same distance, different angles
  m: 7                             # ours (section V: m = 3, "normally m >= 3"); the paper's three
  distance: 0.12                   #   are views 1, 3, 5 (paper.termination.views). ours: distance
  angles_deg: [-45.0, -30.0, -15.0, 0.0, 15.0, 30.0, 45.0]   # ours: around home, each facing it

features:                          # section IV-C, IV-K: histograms and the RBF layer
  bin_size: 3                      # section V-A: b = 3 -> |B| = 86 bins, n = 3 * 86 * 3 = 774
  sigma_min: 0.001                 # ours: floor on sigma_i (eq. 19) while it is undefined
  parts: 1                         # 1: the whole image (the paper). ours, an option: features from
                                   #   P vertical strips (3: left, centre, right), each against the same
                                   #   strip of the stored views; the JDM keeps the whole image (study
                                   #   variant `strips`; docs/notebook.md, 2026-12-17: image strips on
                                   #   the arrivals clock)

calibrate:                         # ours: how psi and psi' are measured (the paper: "purely empirical")
  grid_spacing: 0.05               # arena grid, metres
  grid_headings: 24                # headings per grid position
  local_radius: 0.15               # dense grid around each stored view
  local_spacing: 0.025
  local_heading_deg: 45.0
  local_heading_step_deg: 7.5
  backoff_max: 0.45                # rays backing away from each stored view
  backoff_step: 0.01
  turn_step_deg: 5.0               # full turn on the spot at each stored view (Fig. 1)
  near_radius: 0.15                # a pose farther than this or near_heading_deg from every
  near_heading_deg: 30.0           #   stored view must never terminate
  psi_margin: 0.8                  # psi = margin * lowest statistic over the far poses (0.9 measured:
                                   #   docs/notebook.md, 2026-12-17: psi at 0.9 of the far poses' lowest)
  monotone_tolerance: 0.002        # psi': JDM-bar may dip this much and still count as rising
  view_subsets: [[1, 3, 5], [1, 2, 3, 4, 5], [2, 3, 4], [0, 3, 6]]   # subsets calibrated on
                                   #   their own: the paper's m = 3 (-30, 0, 30 deg), m = 5 (-30..30),
                                   #   and m = 3 at -15, 0, 15 and -45, 0, 45 (study.sweeps)

# ---- the learner: our configuration (the default run); `paper` below is the paper as written.
# Values marked "ours" differ from or add to the paper; README, "Ours against the paper", says why.
actions: [Left_Forward, Right_Forward, Go_Forward, Turn_Left]   # A, section IV-D: the paper's
                                   #   three; ours adds Turn_Left after them: with beta 0.97, SPL 0.68
                                   #   against the three's 0.59 on 16 seeds, held-out success 93 %
                                   #   against 94 % (docs/notebook.md, 2026-12-23: a turn to the left
                                   #   at beta 0.97); both turns: the greedy policy turns back and
                                   #   forth (2026-12-22: turns on the spot)
agent:                             # Sarsa(lambda), sections IV-G..IV-I, Fig. 3
  gamma: 0.99                      # ours (paper: 1, section V-A): a horizon 1/(1 - gamma) of 100
                                   #   steps, past the 58 of the shortest path (0.98 measured:
                                   #   docs/notebook.md, 2026-12-23: a horizon of 100 steps)
  lambda: 0.9                      # ours (paper: 0.8, section V-A)
  alpha0: 0.003                    # eq. 14; value ours (the paper: "a low learning rate")
  n0: 0.06                         # eq. 14; value ours: alpha halves after ~30 arrivals of 500
  alpha_schedule: boyan            # eq. 14
  policy: eps_gibbs                # eq. 15-17, normalised sum
  temperature: 0.1                 # ours (eq. 15 has tau = 1): Q differences are ~0.1-1
  epsilon0: 0.5                    # section V-B: "almost 50%"
  epsilon_min: 0.05                # ours (0.02 measured: docs/notebook.md, 2026-12-21: ε to 0.02)
  epsilon_decay_fraction: 0.09     # ours: epsilon reaches epsilon_min after 45 arrivals (of 500; 90
                                   #   and 25 measured too: docs/notebook.md, 2026-12-16: the ε decay
                                   #   on sixteen seeds)
  epsilon_schedule: exponential    # ours
  epsilon_miss_window: 0           # ours, an option: W > 0 keeps epsilon >= epsilon0 x the share of
                                   #   the last W episodes that missed home (0: off; docs/notebook.md,
                                   #   2026-12-17: epsilon that rises when arrivals stop)
  advantage_gap: 0.97              # ours: beta of advantage learning (Baird 1999; Bellemare et al. 2016):
                                   #   delta -= beta (max_b Q(s, b) - Q(s, a)); 0: Fig. 3's Sarsa error
                                   #   (0.5, 0.9 measured: docs/notebook.md, 2026-12-22: a wider action
                                   #   gap; 2026-12-23: a turn to the left at beta 0.97)
                                   #   (docs/notebook.md, 2026-12-17: advantage learning on sixteen seeds)
  schedule_clock: arrivals         # ours: eps and alpha fall with the episodes that reached home (the
                                   #   paper's 'episodes': "through episodes", section V-B); over 16 seeds
                                   #   no trial is left unlearned (docs/notebook.md, 2026-12-16: the
                                   #   arrivals clock on sixteen seeds)
  traces: dutch                    # ours: true online Sarsa(lambda) (van Seijen et al. 2016); eq. 13's
                                   #   accumulating traces are the paper's (docs/notebook.md, 2026-12-16:
                                   #   true online Sarsa at paper scale)
  update: textbook                 # ours: every theta(a) by its own trace (Fig. 3: only theta(a_t))
  theta_init: 1.0                  # Fig. 3: every weight, the bias too, starts at 1 (unless pessimistic_init)
  centring: true                   # ours: running mean subtracted, bias feature added
  pessimistic_init: false          # Fig. 3's start (true, ours: weights and bias start at
                                   #   0); with centring, theta_0 = 1 makes Q start at 1 + sum of the
                                   #   centred features, higher where the view is like the stored views
  bias_init: 0.0                   # ours (used when pessimistic_init)
  weight_init: 0.0                 # ours (used when pessimistic_init)

reward:                            # eq. 11-12, section IV-L
  shaping: true                    # eq. 12
  potential: true                  # ours: the differential part as potential-based shaping
  potential_gamma: 1.0             # ours
  delta_weight: 100.0              # ours: Phi = -100 * min_j JDM-bar
  position_weight: 0.0             # ours: no 1/JDM position signal (it rewards loitering)
  punishment: 0.0                  # ours (section IV-L: a "severe punishment", value not given)
  stall_cost: -1.0                 # ours: extra cost of a step whose view did not change (a blocked
  stall_tolerance: 0.001           #   move: every JDM-bar moved by less than this)
  jdm_floor: 0.001                 # ours: 1/JDM uses max(JDM, this) (eq. 12's position part)
  step_cost: -1.0                  # section IV-F
  home_cost: 0.0                   # section IV-F: the cost is for steps "without reaching home"
  psi_prime_scale: 1.0             # psi' = this x the calibrated psi'

termination:
  rule: min_view_mean              # ours: Fig. 3's min_j JDM-bar (paper section IV-E: min over c, j)
  views: null                      # ours: all m = 7 stored views (a list of indices: a subset)

starts:                            # where a training episode begins (section V: the training start)
  rule: mixture                    # fixed (the paper) | exploring | curriculum | mixture (ours:
                                   #   it led the screen of the four, docs/notebook.md, 2026-12-16:
                                   #   training starts screened)
  p_fixed: 0.5                     # ours, mixture: probability of the training start
  radius0: 0.25                    # ours, curriculum: first starts within this of home (m)
  growth: 0.01                     # ours, curriculum: metres more per episode that got home
  clearance: 0.02                  # ours: room between the robot and any wall or object

paper:                             # the paper exactly as written (overrides of ours' sections above)
  actions: [Left_Forward, Right_Forward, Go_Forward]   # section IV-D
  features: {parts: 1}             # section IV-K: the whole image's histograms
  agent: {gamma: 1.0, lambda: 0.8, alpha0: 0.0001, temperature: 1.0, traces: accumulating,
          update: paper, theta_init: 1.0, centring: false, pessimistic_init: false,
          schedule_clock: episodes, advantage_gap: 0.0}
  reward: {shaping: true, potential: false, delta_weight: 1.0, position_weight: 1.0, punishment: -5.0,
           stall_cost: 0.0}
  termination: {rule: min_channel_view, psi_prime_from_psi: 1.1764706,  # psi'/psi = 2/1.7 as in section V-A
                views: [1, 3, 5]}  # m = 3 (section V): the views at -30, 0 and 30 degrees
  starts: {rule: fixed}            # section V: every episode from the training start

train:                             # section V: 8 trials x 500 episodes from the training start
  config: ours                     # ours | paper
  seeds: [0, 1, 2, 3, 4, 5, 6, 7]  # one per trial
  episodes: 500
  max_episode_steps: 300           # ours: step limit per training episode (about 5x the shortest path)
  workers: 2                       # trials run in this many processes at once
  log: {jpeg_quality: 75, phi_dtype: float16}
  select:                          # which θ a trial keeps for evaluation (homing/experiment/keep.py)
    rule: validation               # ours: of Q after every 10th of the last 100 episodes, the one whose
                                   #   greedy policy gets home from most validation starts | last: θ after
                                   #   its last episode (the paper: set it with train.config paper)
                                   #   (docs/notebook.md, 2026-12-17: the kept policy on sixteen seeds)
    rank: arrivals_then_steps      # ours: of the candidates with most arrivals, the one with fewest
                                   #   steps over the validation episodes | arrivals: the latest of them
                                   #   (docs/notebook.md, 2026-12-17: the kept policy ranked by steps)
    every: 10
    last: 100
    starts: 24                     # validation starts: free poses drawn as the exploring starts are,
    seed: 4242                     #   from their own seed (the yardstick's is heldout.seed); 48 buy
                                   #   nothing (docs/notebook.md, 2026-12-21: the kept policy chosen
                                   #   on 48 validation starts)

heldout:                           # ours: the yardstick every run is measured on (data/heldout/)
  seed: 2008                       # its own seed: no train, study or evaluate setting moves a start
  starts: 100                      # held-out start poses, stratified over the free space and headings
  cell_size: 0.2                   # spatial strata: cells of 20 cm, starts in proportion to free area
  heading_strata: 4                # and four heading sectors, n/4 starts each
  abductions: 10                   # poses the robot is displaced to mid-way (section VI's abduction claim)
  start_clearance: 0.02
  success_radius: 0.15             # success: the JDM terminated AND the robot is within this
  success_heading_deg: 30.0        #   and this of a stored-view pose (= calibrate near_*); no start
                                   #   lies within success_radius of a stored view
  planner_radius: 0.03             # shortest paths end within this and planner_heading_deg
  planner_heading_deg: 15.0        #   of a stored-view pose
  catchment_spacing: 0.15          # the catchment map's grid: 15 cm apart, centred in the arena,
  catchment_headings: 4            #   four headings each (docs/notebook.md measures its cost)

evaluate:                          # ours: the paper reports no evaluation protocol
  seed: 2008                       # the final policy's action draws
  abduct_after: 20                 # steps from the training start before the displacement
  max_episode_steps: 300           # about 5x the shortest path from the training start
  policies: [greedy, final]
  catchment_trials: null           # every trial's greedy policy runs the catchment grid (k: the first k;
                                   #   docs/notebook.md, 2026-12-16: the catchment on all eight trials)
  distance_edges: [0.3, 0.5, 0.7, 0.9]   # success against the start's distance to home, split here (m)
  confidence: 0.95                 # every interval over trials (BCa bootstrap, homing/experiment/stats.py)
  resamples: 10000
  stability:                       # a trial's last training episodes (the old convergence test is
    window: 50                     #   reported beside it)
    home_share: 0.9                # stable: at least 90 % of them reach home,
    steps_ratio: 2.0               #   on average in at most 2x the shortest path

study:                             # ours against its variants, ranked (homing/experiment/study.py)
  design: reduced                  # which of `designs` runs; the full one: -S study.design=full
  designs:                         # README "The study" gives each one's cost and resolution
    reduced:                       # fits dvc repro's budget (docs/notebook.md, 2026-12-16: the study)
      variants: [ours, paper, no_centring, gamma_1, lambda_0.8, m_3]
      seeds: [100, 101, 102, 103, 104]
      episodes: 40                 # schedules as in train, sized for 500 episodes: a short run ends
                                   #   before epsilon reaches its floor
      window: 10                   # learning measures over the last 10 episodes from the start
      heldout_starts: 8            # greedy policy from 8 held-out starts (2 per heading sector)
    full:                          # section V's scale for every variant
      variants: all
      seeds: [100, 101, 102, 103, 104, 105, 106, 107]
      episodes: 500
      window: 50
      heldout_starts: 100          # every held-out start
  reference: ours                  # every variant is compared with this one
  variants:                        # each: ours with one change undone or one option added (strips),
                                   #   or the paper itself
    ours: {}
    paper: {preset: paper}
    strips: {features: {parts: 3}, agent: {alpha0: 0.001}}    # left, centre, right; alpha * |phi|^2
                                   #   as the whole image's at 0.003
    no_centring: {agent: {centring: false}}
    zero_init: {agent: {pessimistic_init: true}}               # weights and bias start at 0
    paper_reward: {reward: {potential: false, delta_weight: 1.0, position_weight: 1.0, punishment: -5.0}}
    temperature_1: {agent: {temperature: 1.0}}
    paper_update: {agent: {update: paper, traces: accumulating}}   # Fig. 3's update has no true online form
    accumulating_traces: {agent: {traces: accumulating}}       # eq. 13's traces
    gamma_1: {agent: {gamma: 1.0}}
    paper_termination: {termination: {rule: min_channel_view}}
    no_stall_cost: {reward: {stall_cost: 0.0}}
    fixed_start: {starts: {rule: fixed}}                       # section V: every episode from the training start
    episodes_clock: {agent: {schedule_clock: episodes}}        # section V-B: schedules by the episode number
    no_advantage: {agent: {advantage_gap: 0.0}}                # Fig. 3's TD error, no advantage learning
    three_actions: {actions: [Left_Forward, Right_Forward, Go_Forward]}   # the paper's three, no turn on the spot
  sweeps:                          # the paper's future work (section VII): a variant per value
    lambda: {key: agent.lambda, values: [0.0, 0.5, 0.8, 0.95]}   # lambda_0 ... (ours: 0.9)
    m: {key: termination.views, values: {"3": [1, 3, 5], "5": [1, 2, 3, 4, 5]}}  # views within
                                   #   -30..30 deg: m = 3 (the paper's), 5 (ours: all 7, -45..45)
    spread: {key: termination.views, values: {"15": [2, 3, 4], "45": [0, 3, 6]}}  # m = 3 views
                                   #   at -d, 0, d deg (d = 30: m_3)
  not_run:                         # declared, not run: the report says why
    bin_size: >-
      the bin size b (features.bin_size; section V-A: b = 3) changes every feature, so each b
      needs psi and psi' calibrated on its own histograms; calibrate measures one b per run
      (`dvc exp run -S features.bin_size=B` re-calibrates and re-runs the study for one b)
  max_episode_steps: 300
  workers: 2
  confidence: 0.95                 # every interval: stratified bootstrap over trials (rliable)
  resamples: 1000
  seed: 2008                       # the bootstrap's random state
  log: {jpeg_quality: 75, phi_dtype: float16}

baselines:                         # ours: policies that do not learn, on the yardstick (homing/baselines/)
  run: [random_walk, descent_jdm, descent_rms, planner]
  seeds: [0, 1, 2]                 # random walk: one run per seed (the interval); descent and the
                                   #   planner are deterministic: one run, with the first seed
  catchment: [descent_jdm]         # these also run the catchment grid (each grid costs ~1 min)
  workers: 2
  descent: {turn: alternate, tolerance: 0.0}   # Zeil et al.'s run-down: forward while the
                                   #   difference falls, else a turn (sides alternate by bout)
  planner: {refinements: 3, replan_distance: 0.02}   # plan again, tolerances halved, where a plan
                                   #   ends without the JDM terminating; replan if displaced
  deep:                            # deep RL on our env, reward, termination and training starts
    run: [ppo_mlp, dqn_mlp, ppo_cnn]   # homing/baselines/deep.py; []: none
    seeds: [0, 1]                  # every kind once per seed (intervals over seeds)
    budget: 2048                   # env steps of training per run: tiny, learns little (the stage
                                   #   fits make run's time; README "Baselines": larger budgets)
    saves: 1                       # measured untrained and at the budget (saves: k -> k + 1 points)
    downsample: 2                  # ppo_cnn: 80 x 60 images (the view and the 7 stored views)
    ppo_cnn: {n_steps: 256, batch_size: 64, n_epochs: 1, learning_rate: 0.0003, gamma: 0.98,
              gae_lambda: 0.95, clip_range: 0.2, ent_coef: 0.0, vf_coef: 0.5, max_grad_norm: 0.5}
    ppo_mlp: {n_steps: 512, batch_size: 64, n_epochs: 10, learning_rate: 0.0003, gamma: 0.98,
              gae_lambda: 0.95, clip_range: 0.2, ent_coef: 0.0, vf_coef: 0.5, max_grad_norm: 0.5}
    dqn_mlp: {learning_rate: 0.0001, buffer_size: 20000, learning_starts: 500, batch_size: 32,
              gamma: 0.98, train_freq: 4, gradient_steps: 1, target_update_interval: 500,
              exploration_fraction: 0.3, exploration_initial_eps: 1.0, exploration_final_eps: 0.05}

analyze:
  smooth: 10                       # moving mean over this many episodes in Fig. 5
  animation_episodes: [1, -1]      # training episodes of trial 0 in learning.gif (-1: the last)
  animation_frames: 64             # about this many frames in all (2.6 MB for the committed run; docs/notebook.md)
  compare:                         # other runs on the yardstick: label (<= 64 characters) -> their evaluate metrics JSON
                                   #   (rows marked β 0, 0.5 or 0.9 ran with that action gap and with the
                                   #   paper's three actions but for the turns they name; β 0 rows also
                                   #   keep their last θ; every row but ours' ran at agent.gamma 0.98)
    paper (section V, seeds 0-7 x 500): data/metrics/paper_yardstick.json   # README, "Measuring another run"
    ours, seeds 8-15 (the same configuration, another eight seeds): data/metrics/seeds8_15_yardstick.json
    ours, seeds 16-23: data/metrics/seeds16_23_yardstick.json
    ours with agent.gamma 0.98, seeds 0-7: data/metrics/gamma_098_yardstick.json
    ours with agent.gamma 0.98, seeds 8-15: data/metrics/gamma_098_seeds8_15_yardstick.json
    ours with agent.gamma 0.98, seeds 16-23: data/metrics/gamma_098_seeds16_23_yardstick.json
    ours with the paper's three actions, seeds 0-7: data/metrics/three_actions_yardstick.json
    ours (γ 0.98) with calibrate.psi_margin 0.9, seeds 0-7: data/metrics/psi_margin_90_turn_yardstick.json
    ours (γ 0.98) with calibrate.psi_margin 0.9, seeds 8-15: data/metrics/psi_margin_90_turn_seeds8_15_yardstick.json
    ours with agent.advantage_gap 0.9 (and the turn), seeds 0-7: data/metrics/advantage_09_yardstick.json
    ours with agent.advantage_gap 0.9 (and the turn), seeds 8-15: data/metrics/advantage_09_seeds8_15_yardstick.json
    ours with agent.advantage_gap 0.9 (and the turn), seeds 16-23: data/metrics/advantage_09_seeds16_23_yardstick.json
    ours with three actions (β 0.9), seeds 0-7: data/metrics/three_actions_beta_09_yardstick.json
    ours with three actions (β 0.9), seeds 8-15: data/metrics/three_actions_beta_09_seeds8_15_yardstick.json
    ours with three actions (β 0.9), seeds 16-23: data/metrics/three_actions_beta_09_seeds16_23_yardstick.json
    ours with three actions (β 0.5), seeds 0-7: data/metrics/advantage_05_yardstick.json
    ours with three actions (β 0.5), seeds 8-15: data/metrics/advantage_05_seeds8_15_yardstick.json
    ours (β 0.5) with calibrate.psi_margin 0.9, seeds 0-7: data/metrics/psi_margin_90_yardstick.json
    ours (β 0.5) with calibrate.psi_margin 0.9, seeds 8-15: data/metrics/psi_margin_90_seeds8_15_yardstick.json
    ours (β 0.5) on three image strips (features.parts 3), seeds 0-7: data/metrics/strips_kept_yardstick.json
    ours (β 0.5) with turns on the spot, seeds 0-7: data/metrics/turns_yardstick.json
    ours (β 0.5) with agent.epsilon_min 0.02, seeds 0-7: data/metrics/epsilon_min_02_yardstick.json
    ours (β 0.5) ranking its kept Q by arrivals alone, seeds 0-7: data/metrics/ranked_by_arrivals_yardstick.json
    ours (β 0.5) ranking its kept Q by arrivals alone, seeds 8-15: data/metrics/ranked_by_arrivals_seeds8_15_yardstick.json
    ours (β 0.5) keeping its last θ (train.select last), seeds 0-7: data/metrics/last_policy_yardstick.json
    ours (β 0.5) keeping its last θ, seeds 8-15: data/metrics/last_policy_seeds8_15_yardstick.json
    ours without advantage learning (β 0), seeds 0-7: data/metrics/no_advantage_yardstick.json
    ours without advantage learning, seeds 8-15: data/metrics/no_advantage_seeds8_15_yardstick.json
    ours with ε at its floor after 90 arrivals (β 0), seeds 0-7: data/metrics/epsilon_90_arrivals_yardstick.json
    ours with ε at its floor after 90 arrivals (β 0), seeds 8-15: data/metrics/epsilon_90_arrivals_seeds8_15_yardstick.json
    ours with ε at its floor after 25 arrivals (β 0), seeds 0-7: data/metrics/epsilon_25_arrivals_yardstick.json
    ours with ε at its floor after 25 arrivals (β 0), seeds 8-15: data/metrics/epsilon_25_arrivals_seeds8_15_yardstick.json
    ours on the episodes clock (section V-B) (β 0), seeds 0-7: data/metrics/episodes_clock_yardstick.json  # ε: 90 episodes
    ours on the episodes clock (β 0), seeds 8-15: data/metrics/episodes_clock_seeds8_15_yardstick.json
    ours with eq. 13's traces, on the episodes clock (β 0): data/metrics/accumulating_yardstick.json
    ours on three image strips (features.parts 3) (β 0), seeds 0-7: data/metrics/strips_yardstick.json
    ours on three image strips (β 0), seeds 8-15: data/metrics/strips_seeds8_15_yardstick.json
  pooled:                          # one configuration's seed sets pooled (data/metrics/pooled.json):
                                   #   label -> its runs' evaluate metrics; each label is set against the
                                   #   first one by seed, so each lists the first one's seed sets in its
                                   #   order; where one lists fewer or more, the sets both list are paired
    ours, seeds 0-23: [data/metrics/evaluate.json, data/metrics/seeds8_15_yardstick.json, data/metrics/seeds16_23_yardstick.json]
    agent.gamma 0.98, seeds 0-23: [data/metrics/gamma_098_yardstick.json, data/metrics/gamma_098_seeds8_15_yardstick.json, data/metrics/gamma_098_seeds16_23_yardstick.json]
    calibrate.psi_margin 0.9 (γ 0.98), seeds 0-15: [data/metrics/psi_margin_90_turn_yardstick.json, data/metrics/psi_margin_90_turn_seeds8_15_yardstick.json]
    three actions (β 0.9), seeds 0-23: [data/metrics/three_actions_beta_09_yardstick.json, data/metrics/three_actions_beta_09_seeds8_15_yardstick.json, data/metrics/three_actions_beta_09_seeds16_23_yardstick.json]
    agent.advantage_gap 0.9 (and the turn), seeds 0-23: [data/metrics/advantage_09_yardstick.json, data/metrics/advantage_09_seeds8_15_yardstick.json, data/metrics/advantage_09_seeds16_23_yardstick.json]
    agent.advantage_gap 0.5 (three actions), seeds 0-15: [data/metrics/advantage_05_yardstick.json, data/metrics/advantage_05_seeds8_15_yardstick.json]
    calibrate.psi_margin 0.9 (β 0.5), seeds 0-15: [data/metrics/psi_margin_90_yardstick.json, data/metrics/psi_margin_90_seeds8_15_yardstick.json]
    the kept Q ranked by arrivals alone (β 0.5), seeds 0-15: [data/metrics/ranked_by_arrivals_yardstick.json, data/metrics/ranked_by_arrivals_seeds8_15_yardstick.json]
    keeping the last θ (β 0.5), seeds 0-15: [data/metrics/last_policy_yardstick.json, data/metrics/last_policy_seeds8_15_yardstick.json]
    without advantage learning (β 0), seeds 0-15: [data/metrics/no_advantage_yardstick.json, data/metrics/no_advantage_seeds8_15_yardstick.json]
    ε at its floor after 90 arrivals (β 0), seeds 0-15: [data/metrics/epsilon_90_arrivals_yardstick.json, data/metrics/epsilon_90_arrivals_seeds8_15_yardstick.json]
    ε at its floor after 25 arrivals (β 0), seeds 0-15: [data/metrics/epsilon_25_arrivals_yardstick.json, data/metrics/epsilon_25_arrivals_seeds8_15_yardstick.json]
    the episodes clock (ε after 90 episodes) (β 0), seeds 0-15: [data/metrics/episodes_clock_yardstick.json, data/metrics/episodes_clock_seeds8_15_yardstick.json]
    three image strips (features.parts 3) (β 0), seeds 0-15: [data/metrics/strips_yardstick.json, data/metrics/strips_seeds8_15_yardstick.json]
  compare_baselines:               # other runs of the deep baselines: label -> their baselines metrics JSON
    long run: data/metrics/baselines_85k.json   # 3 seeds x 85,221 env steps (README, "Deep-RL baselines")

executor:                          # where trials and evaluations run; no result depends on it
  backend: processes               # processes: `workers` processes here | ray: one Ray task each
  address: null                    # ray: the head as host:port; null: RAY_ADDRESS, else Ray started here
  max_retries: 3                   # ray: a job whose worker or node died runs again (a trial resumes)
  dashboard: false                 # ray started here: serve its dashboard on 127.0.0.1 (needs ray[default])
