# A kitchen, 7 m x 5.6 m, followed on the LEFT (side: left), clockwise. An L of counters
# 0.6 m deep along the south and east walls, a tall fridge standing 0.1 m proud of the
# east counter, an island in the middle with 1.6 m or more round it, a three-sided bay
# in the west wall (45-degree sides, 0.9 m deep), a radiator 0.05 m off the north wall,
# a bin 0.3 m off it (gone round) and a door in a recess in the west wall.
# Held-out world for judging wall followers (benchmarks/heldout4/README.md): frozen; do
# not tune on it, do not run it before the controller is final.
name: kitchen_island
description: "Small left-wall kitchen: an L of counters, a fridge proud of them, an island, a 45-degree bay"
walls:
  # kitchen: a three-sided bay and a door recess in the west wall
  - [[0, 0], [7, 0], [7, 5.6], [0, 5.6], [0, 5.3],
     [-0.25, 5.3], [-0.25, 4.5], [0, 4.5], [0, 4.2], [-0.9, 3.3],
     [-0.9, 1.9], [0, 1], [0, 0]]
  # counter along the south wall
  - [[2.5, 0], [7, 0], [7, 0.6], [2.5, 0.6], [2.5, 0]]
  # counter along the east wall
  - [[6.4, 0.6], [7, 0.6], [7, 3.5], [6.4, 3.5], [6.4, 0.6]]
  # fridge against the east wall, 0.1 m proud of the counter
  - [[6.3, 3.5], [7, 3.5], [7, 4.3], [6.3, 4.3], [6.3, 3.5]]
  # radiator 0.05 m off the north wall
  - [[2.4, 5.45], [3.4, 5.45], [3.4, 5.55], [2.4, 5.55], [2.4, 5.45]]
  # island
  - [[2.4, 2.3], [4.7, 2.3], [4.7, 3.2], [2.4, 3.2], [2.4, 2.3]]
circles:
  - {center: [4, 5.1], radius: 0.2}   # bin 0.3 m off the north wall
start: {x_m: 1.5, y_m: 4.8, yaw_deg: 0}
side: left
