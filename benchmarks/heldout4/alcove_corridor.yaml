# A ring corridor 2.4 m wide round an office core, followed anticlockwise on its outer
# wall (right). The outer wall bends by 30 degrees (a 150-degree corner) and then by 60
# degrees (120 degrees); two alcoves 2 m wide and 1 m deep, radiators 0.05 m off the
# wall, a fire-hose cabinet 0.15 m proud, a bin 0.3 m off the wall (gone round), a door
# in a recess in the west wall.
# Held-out world for judging wall followers (benchmarks/heldout4/README.md): frozen; do
# not tune on it, do not run it before the controller is final.
name: alcove_corridor
description: "Ring corridor: 150- and 120-degree bends, alcoves 2 m x 1 m, radiators 0.05 m off the wall"
walls:
  # outer wall of the ring corridor: alcoves in the south and north walls, a door recess in the west wall
  - [[0, 0], [4, 0], [4, -1], [6, -1], [6, 0],
     [15, 0], [22, 4], [22, 10], [12, 10], [12, 11],
     [10, 11], [10, 10], [0, 10], [0, 5.9], [-0.25, 5.9],
     [-0.25, 5], [0, 5], [0, 0]]
  # the office core, 2.4 m in from the outer wall
  - [[2.4, 2.4], [2.4, 7.6], [19.6, 7.6], [19.6, 5.3928], [14.3626, 2.4],
     [2.4, 2.4]]
  # radiator 0.05 m off the south wall
  - [[8, 0.05], [9.2, 0.05], [9.2, 0.15], [8, 0.15], [8, 0.05]]
  # radiator 0.05 m off the north wall
  - [[3, 9.85], [4.2, 9.85], [4.2, 9.95], [3, 9.95], [3, 9.85]]
  # fire-hose cabinet 0.15 m proud of the east wall
  - [[21.85, 6], [22, 6], [22, 6.8], [21.85, 6.8], [21.85, 6]]
circles:
  - {center: [16, 9.55], radius: 0.15}   # bin 0.3 m off the north wall
start: {x_m: 1.5, y_m: 0.8, yaw_deg: 0}
side: right
