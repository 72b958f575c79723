# Scene 1 plus eight obstacles next to the followed wall, as in the paper's scene 2
# (reconstructed; the figure is missing from our copy). Every obstacle either touches
# the wall or leaves a gap of at most 0.25 m, narrower than the 0.4 m robot, so the
# robot has to get around it rather than squeeze through.
name: scene2
description: "Paper scene 2 (reconstructed): scene 1 plus 8 boxes and pillars at the followed wall"
walls:
  - [[0, 0], [20, 0], [20, 12], [13, 12], [13, 7], [7, 7], [7, 12], [0, 12], [0, 0]]
  # a box built against the bottom wall (0.8 m deep: it reaches the robot's path)
  - [[6, 0], [6, 0.8], [7.5, 0.8], [7.5, 0]]
  # a free-standing box 0.25 m off the bottom wall
  - [[15, 0.25], [16.5, 0.25], [16.5, 1.25], [15, 1.25], [15, 0.25]]
  # a box built against the top-right wall
  - [[17, 12], [17, 11.3], [16, 11.3], [16, 12]]
  # a free-standing box 0.25 m off the top-left wall
  - [[3, 11.0], [4.5, 11.0], [4.5, 11.75], [3, 11.75], [3, 11.0]]
circles:
  - {center: [11.0, 0.5], radius: 0.3}    # pillar 0.2 m off the bottom wall
  - {center: [19.55, 5.0], radius: 0.3}   # pillar 0.15 m off the right wall
  - {center: [10.0, 6.65], radius: 0.3}   # pillar 0.05 m under the notch
  - {center: [0.45, 6.0], radius: 0.3}    # pillar 0.15 m off the left wall
start: {x_m: 3.0, y_m: 0.8, yaw_rad: 0.0}
side: right
