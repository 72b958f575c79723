# A residents' lounge, 14 m x 9 m, followed on the LEFT (side: left), clockwise. In the
# south wall a three-sided bay window (45-degree sides, 2.4 m front, 1 m deep) with a
# window seat; in the east wall a bow window, an arc of 2.5 m radius bulging 1 m out;
# on the north wall a chimney breast 0.5 m proud, a piano 0.1 m off the wall and an
# armchair 0.5 m off it; a radiator 0.05 m off the west wall, a door recess and a
# sideboard. A sofa and a round table in the middle.
# Held-out world for judging wall followers (benchmarks/heldout3/README.md): frozen; do
# not tune on it, do not run it before the controller is final.
name: bay_lounge
description: "Left-wall loop round a lounge: a 45-degree bay window, a bow window of 2.5 m radius, a chimney breast, a piano"
walls:
  # lounge: a three-sided bay window in the south wall, a bow window of 2.5 m radius in the east
  # wall, a chimney breast on the north wall, a door recess in the west wall
  - [[0, 0], [2.8, 0], [3.8, -1], [6.2, -1], [7.2, 0],
     [14, 0], [14, 2.5], [14.1878, 2.6557], [14.3595, 2.829], [14.5135, 3.0181],
     [14.6483, 3.2214], [14.7627, 3.4369], [14.8555, 3.6624], [14.9259, 3.896], [14.9733, 4.1353],
     [14.997, 4.378], [14.997, 4.622], [14.9733, 4.8647], [14.9259, 5.104], [14.8555, 5.3376],
     [14.7627, 5.5631], [14.6483, 5.7786], [14.5135, 5.9819], [14.3595, 6.171], [14.1878, 6.3443],
     [14, 6.5], [14, 9], [7.8, 9], [7.8, 8.5], [6, 8.5],
     [6, 9], [0, 9], [0, 7], [-0.25, 7], [-0.25, 6],
     [0, 6], [0, 0]]
  # window seat across the bay
  - [[3.8, -1], [6.2, -1], [6.2, -0.55], [3.8, -0.55], [3.8, -1]]
  # sideboard against the south wall
  - [[9, 0], [10.5, 0], [10.5, 0.45], [9, 0.45], [9, 0]]
  # piano 0.1 m off the north wall
  - [[10, 8.3], [11.5, 8.3], [11.5, 8.9], [10, 8.9], [10, 8.3]]
  # radiator 0.05 m off the west wall
  - [[0.05, 2], [0.15, 2], [0.15, 3], [0.05, 3], [0.05, 2]]
  # sofa in the middle
  - [[5, 3.5], [8, 3.5], [8, 4.4], [5, 4.4], [5, 3.5]]
circles:
  - {center: [3.5, 8.1], radius: 0.4}   # armchair 0.5 m off the north wall
  - {center: [10.5, 5.5], radius: 0.5}   # round table
start: {x_m: 12.5, y_m: 0.8, yaw_deg: 180}
side: left
