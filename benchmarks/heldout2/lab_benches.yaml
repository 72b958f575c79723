# An L-shaped laboratory (a 26 m x 9 m wing and a 10 m x 11 m wing), followed
# anticlockwise. Benches 0.75 m deep stand against the walls with 1 m gaps (too narrow
# to enter) and one 2.2 m gap; a 0.9 m fume hood; a sink unit, a glass cabinet and an
# eye-wash station; two gas cylinders (0.12 m radius) against the wall; a 3.5 m x 0.9 m
# peninsula bench standing out of the north wall (a 180-degree turn round its end); the
# outer corner where the two wings meet; a 5 m x 3.3 m storeroom through a 1.8 m door
# in a 0.2 m wall, with a shelf along its back. An island bench in the middle.
# Held-out world for judging wall followers (benchmarks/heldout2/README.md): frozen; do
# not tune on it, do not run it before the controller is final.
name: lab_benches
description: "L-shaped lab: benches at the walls, a fume hood, a peninsula bench, gas cylinders and a storeroom door"
walls:
  # outer wall with the peninsula bench and the storeroom
  - [[0, 0], [26, 0], [26, 9], [17.9, 9], [17.9, 5.5],
     [17, 5.5], [17, 9], [10, 9], [10, 20], [6.8, 20],
     [6.8, 20.2], [8, 20.2], [8, 23.5], [3, 23.5], [3, 20.2],
     [5, 20.2], [5, 20], [0, 20], [0, 0]]
  # benches and a fume hood on the south wall
  - [[2, 0], [8, 0], [8, 0.75], [2, 0.75], [2, 0]]
  - [[9, 0], [14, 0], [14, 0.75], [9, 0.75], [9, 0]]
  - [[16.2, 0], [22, 0], [22, 0.75], [16.2, 0.75], [16.2, 0]]
  - [[23, 0], [24.8, 0], [24.8, 0.9], [23, 0.9], [23, 0]]
  # sink unit, glass cabinet, benches on the inner and west walls, a shelf, an eye-wash
  - [[25.4, 6.2], [26, 6.2], [26, 7.4], [25.4, 7.4], [25.4, 6.2]]
  - [[12, 8.5], [14, 8.5], [14, 9], [12, 9], [12, 8.5]]
  - [[9.25, 10.5], [10, 10.5], [10, 16], [9.25, 16], [9.25, 10.5]]
  - [[3.5, 23.1], [7.5, 23.1], [7.5, 23.5], [3.5, 23.5], [3.5, 23.1]]
  - [[0, 12], [0.75, 12], [0.75, 16], [0, 16], [0, 12]]
  - [[0, 7], [0.3, 7], [0.3, 7.3], [0, 7.3], [0, 7]]
  # island bench
  - [[2, 3.5], [7, 3.5], [7, 5], [2, 5], [2, 3.5]]
circles:
  - {center: [22, 8.86], radius: 0.12}   # gas cylinders against the north wall
  - {center: [22.26, 8.86], radius: 0.12}
start: {x_m: 25.2, y_m: 3.5, yaw_deg: 90}
side: right
