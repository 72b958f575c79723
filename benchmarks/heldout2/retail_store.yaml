# A 36 m x 24 m shop floor, followed anticlockwise along its walls: a 4 m x 2.5 m
# entrance vestibule (a U-turn), a trolley bay 0.2 m off the front wall, wall shelving
# 0.5 m deep on the east wall in three units (a 0.9 m gap between two) and 0.45 m deep
# on the back wall with 5 cm end panels standing 0.15 m proud every 4 m, a 2 m
# stock-room door between the back-wall runs, a 10 m gondola run standing 1 m off the
# east wall (out along it, a 180-degree turn round its 1.6 m end cap, back), a freezer
# run and three round produce tables 1 m off the west wall. Four free-standing
# gondolas with end caps and three checkout counters in the middle.
# Held-out world for judging wall followers (benchmarks/heldout2/README.md): frozen; do
# not tune on it, do not run it before the controller is final.
name: retail_store
description: "Shop floor: wall shelving with proud end panels, a gondola run with an end cap, freezers, produce tables, a vestibule"
walls:
  # outer wall, entrance vestibule, stock-room door
  - [[0, 0], [28, 0], [28, -2.5], [32, -2.5], [32, 0],
     [36, 0], [36, 24], [18, 24], [18, 24.3], [16, 24.3],
     [16, 24], [0, 24], [0, 0]]
  # back-wall shelving with end panels
  - [[18, 24], [18, 23.55], [21.975, 23.55], [21.975, 23.4], [22.025, 23.4],
     [22.025, 23.55], [25.975, 23.55], [25.975, 23.4], [26.025, 23.4], [26.025, 23.55],
     [29.975, 23.55], [29.975, 23.4], [30.025, 23.4], [30.025, 23.55], [33.975, 23.55],
     [33.975, 23.4], [34.025, 23.4], [34.025, 23.55], [35.5, 23.55], [35.5, 24],
     [18, 24]]
  - [[0, 24], [0, 23.55], [3.975, 23.55], [3.975, 23.4], [4.025, 23.4],
     [4.025, 23.55], [7.975, 23.55], [7.975, 23.4], [8.025, 23.4], [8.025, 23.55],
     [11.975, 23.55], [11.975, 23.4], [12.025, 23.4], [12.025, 23.55], [16, 23.55],
     [16, 24], [0, 24]]
  # east-wall shelving
  - [[35.5, 2], [36, 2], [36, 8], [35.5, 8], [35.5, 2]]
  - [[35.5, 8.9], [36, 8.9], [36, 16.6], [35.5, 16.6], [35.5, 8.9]]
  - [[35.5, 19.4], [36, 19.4], [36, 23.55], [35.5, 23.55], [35.5, 19.4]]
  # gondola run off the east shelving, with its end cap
  - [[24.8, 17.4], [35, 17.4], [35, 18.6], [24.8, 18.6], [24.8, 17.4]]
  - [[24.2, 17.2], [24.8, 17.2], [24.8, 18.8], [24.2, 18.8], [24.2, 17.2]]
  # free-standing gondolas with end caps
  - [[7.4, 6.5], [8.6, 6.5], [8.6, 19.5], [7.4, 19.5], [7.4, 6.5]]
  - [[7.2, 5.9], [8.8, 5.9], [8.8, 6.5], [7.2, 6.5], [7.2, 5.9]]
  - [[7.2, 19.5], [8.8, 19.5], [8.8, 20.1], [7.2, 20.1], [7.2, 19.5]]
  - [[11, 6.5], [12.2, 6.5], [12.2, 19.5], [11, 19.5], [11, 6.5]]
  - [[10.8, 5.9], [12.4, 5.9], [12.4, 6.5], [10.8, 6.5], [10.8, 5.9]]
  - [[10.8, 19.5], [12.4, 19.5], [12.4, 20.1], [10.8, 20.1], [10.8, 19.5]]
  - [[14.6, 6.5], [15.8, 6.5], [15.8, 19.5], [14.6, 19.5], [14.6, 6.5]]
  - [[14.4, 5.9], [16, 5.9], [16, 6.5], [14.4, 6.5], [14.4, 5.9]]
  - [[14.4, 19.5], [16, 19.5], [16, 20.1], [14.4, 20.1], [14.4, 19.5]]
  - [[18.2, 6.5], [19.4, 6.5], [19.4, 19.5], [18.2, 19.5], [18.2, 6.5]]
  - [[18, 5.9], [19.6, 5.9], [19.6, 6.5], [18, 6.5], [18, 5.9]]
  - [[18, 19.5], [19.6, 19.5], [19.6, 20.1], [18, 20.1], [18, 19.5]]
  # checkout counters, trolley bay, freezer run
  - [[21.5, 3.5], [22.4, 3.5], [22.4, 6.5], [21.5, 6.5], [21.5, 3.5]]
  - [[23.5, 3.5], [24.4, 3.5], [24.4, 6.5], [23.5, 6.5], [23.5, 3.5]]
  - [[25.5, 3.5], [26.4, 3.5], [26.4, 6.5], [25.5, 6.5], [25.5, 3.5]]
  - [[6, 0.2], [10, 0.2], [10, 1.4], [6, 1.4], [6, 0.2]]
  - [[0, 3], [0.9, 3], [0.9, 10], [0, 10], [0, 3]]
circles:
  - {center: [1.7, 13.5], radius: 0.7}   # produce tables 1 m off the west wall
  - {center: [1.7, 15.9], radius: 0.7}
  - {center: [1.7, 18.3], radius: 0.7}
start: {x_m: 3, y_m: 0.8, yaw_deg: 0}
side: right
