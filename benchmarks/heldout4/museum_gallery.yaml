# A museum gallery, 25 m x 13 m, followed anticlockwise on its walls (right). The east
# end is canted: the walls meet at 121 and 149 degrees. A 2 m doorway in the west wall
# opens into a 6 m x 7 m side gallery with a round plinth in its middle (the robot goes
# through and round it). A square plinth 0.4 m off the south wall, a round plinth 0.7 m
# off it, a display case against it; a column 0.3 m off the east wall; a square plinth
# 0.9 m off the north wall (all gone round) and a round plinth 1.8 m off it (passed
# between). A bench and a free-standing display partition in the middle.
# Held-out world for judging wall followers (benchmarks/heldout4/README.md): frozen; do
# not tune on it, do not run it before the controller is final.
name: museum_gallery
description: "Gallery with a canted end, a doorway into a side gallery, plinths 0.4-1.8 m off the walls"
walls:
  # gallery: canted east end, a 2 m doorway in the 0.2 m west wall into the side gallery
  - [[0, 0], [22, 0], [25, 5], [25, 8], [22, 13],
     [0, 13], [0, 7.5], [-0.2, 7.5], [-0.2, 10], [-6.2, 10],
     [-6.2, 3], [-0.2, 3], [-0.2, 5.5], [0, 5.5], [0, 0]]
  # square plinth 0.4 m off the south wall
  - [[6, 0.4], [6.6, 0.4], [6.6, 1], [6, 1], [6, 0.4]]
  # display case against the south wall
  - [[17, 0], [19.5, 0], [19.5, 0.5], [17, 0.5], [17, 0]]
  # square plinth 0.9 m off the north wall
  - [[14, 11.3], [14.8, 11.3], [14.8, 12.1], [14, 12.1], [14, 11.3]]
  # bench in the middle
  - [[8, 5.5], [14, 5.5], [14, 6.5], [8, 6.5], [8, 5.5]]
  # display partition in the middle
  - [[17, 6], [17.2, 6], [17.2, 10], [17, 10], [17, 6]]
circles:
  - {center: [12, 1.05], radius: 0.35}   # round plinth 0.7 m off the south wall
  - {center: [8, 10.9], radius: 0.3}   # round plinth 1.8 m off the north wall
  - {center: [24.45, 6.5], radius: 0.25}   # column 0.3 m off the east wall
  - {center: [-3.2, 6.5], radius: 0.4}   # round plinth in the side gallery
start: {x_m: 2, y_m: 0.8, yaw_deg: 0}
side: right
