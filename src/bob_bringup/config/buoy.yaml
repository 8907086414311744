# One buoy: every node of it (agent, GPS, sensor and drive bridges, safety gate) from this file.
#   ros2 launch bob_bringup buoy.launch.py config:=buoy.yaml namespace:=/fleet_a/bob_3
#   bob-buoy-config buoy.yaml            # checks it and prints the nodes' parameters
# docs/DEPLOY.md describes every key.
buoy:
  fleet_size: 20
  datum: [59.9000, 10.7000]          # lat, lon (degrees, WGS84): the origin of the map frame
  geofence:                          # a simple polygon of [lat, lon] vertices
    - [59.8950, 10.6900]
    - [59.9050, 10.6900]
    - [59.9050, 10.7100]
    - [59.8950, 10.7100]
  home: [59.9000, 10.7000]           # where `return` goes
agent:                               # bob-agent-lifecycle's parameters
  rate: 1.0                          # steps on its clock: 1 step a second
  seconds_per_step: 1.0
  metres_per_unit: 10.0              # a model unit is 10 m
  arena: 0.0                         # no square bound: the geofence bounds the buoy
  k: 6
gps:
  max_horizontal_std_m: 5.0
  max_distance_m: 5000.0
sensor:
  max_age_s: 1.0
  max_range_m: 300.0
drive:
  max_speed: 1.5
  max_yaw_rate: 0.4
  turn_time_s: 2.0
  max_course_error: 1.5708           # more than 90 degrees off: turn in place
gate:
  pose_timeout_s: 3.0
  geofence_margin_m: 20.0
  return_speed: 1.0
  rate: 2.0
