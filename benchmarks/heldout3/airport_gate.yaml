# An airport gate lounge, about 44 m x 16 m, drawn turned by 17 degrees so that no wall
# is on an axis; followed anticlockwise on its outer wall (right). Round glazing
# columns stand 0.35 m off the glazed south wall (the robot goes round each); a
# jet-bridge door alcove 2.4 m wide and 1.5 m deep; the east end is angled (56
# degrees to the glazing) with the gate desk against it; a charging pillar 0.2 m off
# the east wall; bench seats against the north wall and a seat row 1.8 m off it
# (passed between); an angled north-west corner with a water fountain; a door recess
# in the west wall. Two long seat rows in the middle.
# Held-out world for judging wall followers (benchmarks/heldout3/README.md): frozen; do
# not tune on it, do not run it before the controller is final.
name: airport_gate
description: "Gate lounge turned 17 degrees: glazing columns 0.35 m off the wall, a jet-bridge alcove, angled ends"
walls:
  # gate lounge: glazed south wall with the jet-bridge door alcove, the angled east end, the
  # angled north-west corner, a door recess in the west wall
  - [[0, 0], [33.4707, 10.233], [33.9092, 8.7986], [36.2044, 9.5002], [35.7658, 10.9347],
     [38.2522, 11.6949], [40.3232, 18.6022], [37.3995, 28.1652], [1.0599, 17.0551], [-2.9237, 9.563],
     [-1.6958, 5.5466], [-1.9826, 5.4589], [-1.4564, 3.7375], [-1.1695, 3.8252], [0, 0]]
  # gate desk against the angled east wall
  - [[38.9989, 14.1853], [39.5733, 16.1011], [38.9028, 16.3021], [38.3284, 14.3864], [38.9989, 14.1853]]
  # charging pillar 0.2 m off the east wall
  - [[38.8723, 21.2957], [39.2548, 21.4126], [39.1379, 21.7951], [38.7553, 21.6782], [38.8723, 21.2957]]
  # bench seats against the north wall
  - [[14.6236, 20.5745], [20.3614, 22.3288], [20.186, 22.9025], [14.4481, 21.1483], [14.6236, 20.5745]]
  # seat row 1.8 m off the north wall
  - [[5.5868, 15.9295], [12.2809, 17.9761], [12.1055, 18.5498], [5.4114, 16.5032], [5.5868, 15.9295]]
  # water fountain against the north-west wall
  - [[-0.7241, 13.6999], [-1.0058, 13.1701], [-0.6526, 12.9823], [-0.3709, 13.5121], [-0.7241, 13.6999]]
  # seat rows in the middle
  - [[8.1012, 7.7052], [27.2273, 13.5527], [27.0519, 14.1265], [7.9258, 8.279], [8.1012, 7.7052]]
  - [[7.1071, 10.9567], [26.2332, 16.8041], [26.0578, 17.3779], [6.9317, 11.5305], [7.1071, 10.9567]]
circles:
  - {center: [7.4896, 2.8649], radius: 0.2}   # glazing column 0.35 m off the south wall
  - {center: [13.2275, 4.6192], radius: 0.2}   # glazing column 0.35 m off the south wall
  - {center: [18.9653, 6.3734], radius: 0.2}   # glazing column 0.35 m off the south wall
  - {center: [24.7031, 8.1276], radius: 0.2}   # glazing column 0.35 m off the south wall
  - {center: [30.4409, 9.8819], radius: 0.2}   # glazing column 0.35 m off the south wall
start: {x_m: 2.635, y_m: 1.6422, yaw_deg: 17}
side: right
