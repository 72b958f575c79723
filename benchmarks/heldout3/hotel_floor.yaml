# A hotel floor: a ring corridor 2.4 m wide (3 m on the west side, 4 m at the lift
# lobby) round a 32 m x 8 m core of lifts, stairs and service rooms. Followed on the
# LEFT (side: left) along the core, anticlockwise, so every corner of the core is an
# outer corner, one of them rounded (1.5 m radius). On the core: two lift doors in
# 0.15 m recesses, a cupboard door whose leaf stands open 0.65 m into the corridor
# (1.75 m clear beside it), an ice-machine alcove 1.6 m wide, a stair door recess, a
# fire-hose reel cabinet and a vending machine standing proud. The guest-room doors
# are on the outer walls, in 0.3 m recesses, with a room-service trolley parked there.
# Held-out world for judging wall followers (benchmarks/heldout3/README.md): frozen; do
# not tune on it, do not run it before the controller is final.
name: hotel_floor
description: "Left-wall loop round a hotel core: lift recesses, an open cupboard door, an ice-machine alcove, a vending machine"
walls:
  # the core (lifts, stairs, service rooms), followed: lift doors in 0.15 m recesses, a cupboard
  # door, an ice-machine alcove, a stair door recess, a rounded corner
  - [[0, 0], [10, 0], [10, 0.15], [11.2, 0.15], [11.2, 0],
     [12.4, 0], [12.4, 0.15], [13.6, 0.15], [13.6, 0], [20, 0],
     [20, 0.2], [20.9, 0.2], [20.9, 0], [32, 0], [32, 3.2],
     [31, 3.2], [31, 4.8], [32, 4.8], [32, 8], [25.2, 8],
     [25.2, 7.75], [24, 7.75], [24, 8], [1.5, 8], [1.2074, 7.9712],
     [0.926, 7.8858], [0.6666, 7.7472], [0.4393, 7.5607], [0.2528, 7.3334], [0.1142, 7.074],
     [0.0288, 6.7926], [0, 6.5], [0, 0]]
  # the outer walls with guest-room doors in 0.3 m recesses and the lift lobby
  - [[-3, -2.4], [1, -2.4], [1, -2.7], [1.95, -2.7], [1.95, -2.4],
     [5, -2.4], [5, -2.7], [5.95, -2.7], [5.95, -2.4], [8, -2.4],
     [8, -4], [16, -4], [16, -2.4], [19, -2.4], [19, -2.7],
     [19.95, -2.7], [19.95, -2.4], [23, -2.4], [23, -2.7], [23.95, -2.7],
     [23.95, -2.4], [27, -2.4], [27, -2.7], [27.95, -2.7], [27.95, -2.4],
     [34.4, -2.4], [34.4, 10.4], [29.95, 10.4], [29.95, 10.7], [29, 10.7],
     [29, 10.4], [25.45, 10.4], [25.45, 10.7], [24.5, 10.7], [24.5, 10.4],
     [20.95, 10.4], [20.95, 10.7], [20, 10.7], [20, 10.4], [11.95, 10.4],
     [11.95, 10.7], [11, 10.7], [11, 10.4], [7.45, 10.4], [7.45, 10.7],
     [6.5, 10.7], [6.5, 10.4], [2.95, 10.4], [2.95, 10.7], [2, 10.7],
     [2, 10.4], [-3, 10.4], [-3, -2.4]]
  # cupboard door leaf standing open into the corridor
  - [[20.9, -0.65], [20.94, -0.65], [20.94, 0.2], [20.9, 0.2], [20.9, -0.65]]
  # ice machine at the back of the alcove
  - [[31, 3.45], [31.7, 3.45], [31.7, 4.55], [31, 4.55], [31, 3.45]]
  # fire-hose reel cabinet on the core's north wall
  - [[14, 8], [14.8, 8], [14.8, 8.25], [14, 8.25], [14, 8]]
  # vending machine against the core's west wall
  - [[-0.75, 3], [0, 3], [0, 4], [-0.75, 4], [-0.75, 3]]
  # room-service trolley at the north outer wall
  - [[6, 9.8], [7.5, 9.8], [7.5, 10.4], [6, 10.4], [6, 9.8]]
start: {x_m: 4, y_m: -0.8, yaw_deg: 0}
side: left
