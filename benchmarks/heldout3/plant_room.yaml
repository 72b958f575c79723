# A small basement plant room, 9 m x 7 m, followed anticlockwise on its walls (right):
# a boiler 0.5 m off the south wall, two pipe risers 0.15 m off it, a round hot-water
# tank 0.3 m off the east wall, a control panel, a workbench and shelving against the
# walls, a pump set 0.2 m off the west wall and the door in a recess. A water-treatment
# unit stands in the middle; every passage round it is 1.8 m or wider.
# Held-out world for judging wall followers (benchmarks/heldout3/README.md): frozen; do
# not tune on it, do not run it before the controller is final.
name: plant_room
description: "Small plant room: a boiler 0.5 m off the wall, a round tank 0.3 m off it, pipe risers, a pump set"
walls:
  # plant room, the door in a 0.25 m recess in the west wall
  - [[0, 0], [9, 0], [9, 7], [0, 7], [0, 4.2],
     [-0.25, 4.2], [-0.25, 3], [0, 3], [0, 0]]
  # boiler 0.5 m off the south wall
  - [[3, 0.5], [5, 0.5], [5, 1.7], [3, 1.7], [3, 0.5]]
  # control panel against the east wall
  - [[8.7, 5], [9, 5], [9, 6.2], [8.7, 6.2], [8.7, 5]]
  # workbench against the north wall
  - [[5, 6.3], [7, 6.3], [7, 7], [5, 7], [5, 6.3]]
  # shelving against the north wall
  - [[2.5, 6.6], [4, 6.6], [4, 7], [2.5, 7], [2.5, 6.6]]
  # pump set 0.2 m off the west wall
  - [[0.2, 5], [0.8, 5], [0.8, 5.8], [0.2, 5.8], [0.2, 5]]
  # water-treatment unit in the middle
  - [[3.5, 3.6], [6, 3.6], [6, 4.5], [3.5, 4.5], [3.5, 3.6]]
circles:
  - {center: [6, 0.23], radius: 0.08}   # pipe risers 0.15 m off the south wall
  - {center: [6.3, 0.23], radius: 0.08}
  - {center: [8.1, 2.6], radius: 0.6}   # hot-water tank 0.3 m off the east wall
start: {x_m: 1.5, y_m: 0.8, yaw_deg: 0}
side: right
