# A small clinic waiting room, 6 m x 5.5 m, followed on the LEFT (side: left),
# clockwise. The reception counter cuts the north-east corner at 45 degrees (two
# 135-degree corners); rows of seats stand against the south and west walls, a door in
# a recess in the west wall, a water cooler 0.3 m off the north wall and a plant pot
# 0.5 m off the east wall (both gone round), a round coffee table in the middle.
# Held-out world for judging wall followers (benchmarks/heldout4/README.md): frozen; do
# not tune on it, do not run it before the controller is final.
name: clinic_waiting
description: "Small left-wall waiting room: a 45-degree reception counter, seat rows, a cooler 0.3 m off the wall"
walls:
  # waiting room: the reception counter across the north-east corner, a door recess in the west wall
  - [[0, 0], [6, 0], [6, 4], [4.5, 5.5], [0, 5.5],
     [0, 2.4], [-0.2, 2.4], [-0.2, 1.4], [0, 1.4], [0, 0]]
  # seat row against the south wall
  - [[0, 0], [2.8, 0], [2.8, 0.5], [0, 0.5], [0, 0]]
  # seat row against the west wall
  - [[0, 3.2], [0.5, 3.2], [0.5, 5.5], [0, 5.5], [0, 3.2]]
circles:
  - {center: [2.6, 5], radius: 0.2}   # water cooler 0.3 m off the north wall
  - {center: [5.25, 2.5], radius: 0.25}   # plant pot 0.5 m off the east wall
  - {center: [3, 2.75], radius: 0.35}   # coffee table
start: {x_m: 4.5, y_m: 0.8, yaw_deg: 180}
side: left
