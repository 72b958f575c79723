# A library reading room, 30 m x 16 m, followed anticlockwise on its outer wall (right).
# On the south wall two runs of 0.35 m wall bookcases 0.9 m apart, a radiator on
# brackets 0.05 m off the wall and a round column 0.5 m off it (the robot goes round
# it). Four 4 m book ranges stand out of the east wall with 2 m aisles (1.8 m between
# their end panels, which stand 0.1 m wider than the ranges): the robot goes into each
# aisle and round each range end. Four columns 2 m off the north wall (passed between
# wall and columns), a display cabinet against it, a quarter-round north-west corner
# of 3 m radius, a catalogue cabinet and a column 0.9 m off the west wall, and a door
# recess. Reading tables and a kiosk in the middle.
# Held-out world for judging wall followers (benchmarks/heldout3/README.md): frozen; do
# not tune on it, do not run it before the controller is final.
name: library_stacks
description: "Library reading room: wall bookcases, book ranges with 1.8 m aisles, columns 0.5, 0.9 and 2 m off the wall"
walls:
  # reading room, a quarter-round north-west corner (3 m), the entrance door recess
  - [[0, 0], [30, 0], [30, 16], [3, 16], [2.7059, 15.9856],
     [2.4147, 15.9424], [2.1291, 15.8708], [1.8519, 15.7716], [1.5858, 15.6458], [1.3333, 15.4944],
     [1.0968, 15.319], [0.8787, 15.1213], [0.681, 14.9032], [0.5056, 14.6667], [0.3542, 14.4142],
     [0.2284, 14.1481], [0.1292, 13.8709], [0.0576, 13.5853], [0.0144, 13.2941], [0, 13],
     [0, 8.9], [-0.3, 8.9], [-0.3, 7.1], [0, 7.1], [0, 0]]
  # wall bookcases on the south wall, 0.9 m apart
  - [[5, 0], [11, 0], [11, 0.35], [5, 0.35], [5, 0]]
  - [[11.9, 0], [17.9, 0], [17.9, 0.35], [11.9, 0.35], [11.9, 0]]
  # radiator 0.05 m off the south wall
  - [[20, 0.05], [21.2, 0.05], [21.2, 0.2], [20, 0.2], [20, 0.05]]
  # book range 1 against the east wall
  - [[26, 3], [30, 3], [30, 3.5], [26, 3.5], [26, 3]]
  # its end panel, 0.1 m wider each side
  - [[25.95, 2.9], [26, 2.9], [26, 3.6], [25.95, 3.6], [25.95, 2.9]]
  # book range 2
  - [[26, 5.5], [30, 5.5], [30, 6], [26, 6], [26, 5.5]]
  # its end panel, 0.1 m wider each side
  - [[25.95, 5.4], [26, 5.4], [26, 6.1], [25.95, 6.1], [25.95, 5.4]]
  # book range 3
  - [[26, 8], [30, 8], [30, 8.5], [26, 8.5], [26, 8]]
  # its end panel, 0.1 m wider each side
  - [[25.95, 7.9], [26, 7.9], [26, 8.6], [25.95, 8.6], [25.95, 7.9]]
  # book range 4
  - [[26, 10.5], [30, 10.5], [30, 11], [26, 11], [26, 10.5]]
  # its end panel, 0.1 m wider each side
  - [[25.95, 10.4], [26, 10.4], [26, 11.1], [25.95, 11.1], [25.95, 10.4]]
  # display cabinet against the north wall
  - [[9, 15.5], [11, 15.5], [11, 16], [9, 16], [9, 15.5]]
  # catalogue cabinet against the west wall
  - [[0, 10.5], [0.6, 10.5], [0.6, 12], [0, 12], [0, 10.5]]
  # reading tables
  - [[8, 5], [12, 5], [12, 7], [8, 7], [8, 5]]
  - [[15, 5], [19, 5], [19, 7], [15, 7], [15, 5]]
  - [[8, 9], [12, 9], [12, 11], [8, 11], [8, 9]]
  - [[15, 9], [19, 9], [19, 11], [15, 11], [15, 9]]
circles:
  - {center: [24.5, 0.8], radius: 0.3}   # column 0.5 m off the south wall
  - {center: [1.2, 4], radius: 0.3}   # column 0.9 m off the west wall
  - {center: [7, 13.7], radius: 0.3}   # column 2 m off the north wall
  - {center: [13, 13.7], radius: 0.3}   # column 2 m off the north wall
  - {center: [19, 13.7], radius: 0.3}   # column 2 m off the north wall
  - {center: [25, 13.7], radius: 0.3}   # column 2 m off the north wall
  - {center: [22.5, 8], radius: 0.6}   # catalogue kiosk
start: {x_m: 2.5, y_m: 0.8, yaw_deg: 0}
side: right
