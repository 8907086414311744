# The density study (Kwa et al., Swarm Intelligence 2023): a non-evasive waypoint target.
name: non-evasive
world:
  arena: 30.0           # L: the arena is [-L/2, L/2]^2
  wall_margin: 0.5      # agents are clamped to [-(L/2 - margin), L/2 - margin]
  sensing_radius: 1.0   # rho: sensing and coverage radius
fleet:
  agents: 50            # N
  fast: 0               # how many of the N are BoB-1 (the last indices)
  k: 15                 # topological neighbours of a slow agent
  k_fast: null          # of a fast agent (null: same as k)
  v_slow: 0.1           # BoB-0 v_max
  v_fast: 0.26          # BoB-1 v_max
agent:
  t_mem: 20             # memory length (steps)
  omega: 2.0            # inertia weight
  c: 2.0                # attraction gain
  r_min: 2.0            # repulsion radius bounds and steps
  r_max: 6.0
  dr_search: 0.1
  dr_track: 0.75
  exponent: 6.0         # d
  eps: 1.0e-9
  speed_rule: cap       # cap | normalise
targets:
  count: 1              # J
  policy: waypoint       # evasive | waypoint | flee
  speed: 0.15           # v_o
  t_limit: 10
  t_evade: 30
  d_tt: 1.0
  repulsion_radius: 1.0 # rho_R
  exponent: 6.0
  eps: 1.0e-9
  counter: leaky        # leaky | strict
  free_motion: straight # straight | waypoint
  waypoint_reach: 1.5
  waypoint_timeout: 200
radio:                  # docs/model.md section 9.1 (all off: the ideal radio)
  range: null           # r_c: beacons heard from at most this far (null: unlimited)
  loss: 0.0             # probability that a beacon in range is lost
  delay: 0              # largest delay of a beacon, steps (uniform 0..delay)
  max_age: 0            # a held beacon is used while at most this many steps old
sensing:                # docs/model.md section 9.2 (all off: perfect sensing)
  pose_sigma: 0.0       # own-position error, standard deviation per axis
  p_detect: 1.0         # probability of detecting a target within rho
  detect_sigma: 0.0     # detected target's position error, standard deviation per axis
engine:
  update_order: synchronous  # synchronous | sequential
run:
  steps: 400000
  seed: 0
  replicas: 1
  window: 1000          # steps per window of the metric series
