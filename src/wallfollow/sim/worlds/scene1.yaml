# The paper's simulation scene 1, reconstructed (the paper's figure is missing from our
# copy): a closed indoor loop with long straight walls. Followed on the right, the loop
# is 74 m of wall with 6 inner corners (the robot turns left) and 2 outer corners (the
# notch that juts into the room from the top wall; the robot turns right around it).
name: scene1
description: "Paper scene 1 (reconstructed): 20 m x 12 m room with a 6 m x 5 m notch; 74 m loop, 6 inner + 2 outer corners"
walls:
  # Counter-clockwise, so a robot keeping this wall on its right drives the whole loop.
  - [[0, 0], [20, 0], [20, 12], [13, 12], [13, 7], [7, 7], [7, 12], [0, 12], [0, 0]]
start: {x_m: 3.0, y_m: 0.8, yaw_rad: 0.0}   # on the 20 m bottom wall, 0.8 m from it, heading +x
side: right
