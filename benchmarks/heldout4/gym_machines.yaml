# A gym, 22 m x 14 m, followed anticlockwise on its walls (right). Five treadmills stand
# out of the south wall, 2 m long with 0.9 m between them; two rowing machines 0.3 m off
# the south wall; a round pillar 0.8 m off the east wall and a cable machine against it;
# the north-east corner is a quarter-round of 2.5 m radius; a weight rack 0.5 m off the
# north wall, a dumbbell rack against it and a 2 m x 1.2 m lobby recess in it; stacked
# boxes against the west wall and a column 2 m off it (passed between). Benches and a
# squat rack in the middle.
# Held-out world for judging wall followers (benchmarks/heldout4/README.md): frozen; do
# not tune on it, do not run it before the controller is final.
name: gym_machines
description: "Gym: treadmills out of the wall 0.9 m apart, rowers 0.3 m off it, a pillar, a rounded corner"
walls:
  # gym: the north-east corner a quarter-round of 2.5 m radius, a lobby recess in the north wall
  - [[0, 0], [22, 0], [22, 11.5], [21.9786, 11.8263], [21.9148, 12.147],
     [21.8097, 12.4567], [21.6651, 12.75], [21.4834, 13.0219], [21.2678, 13.2678], [21.0219, 13.4834],
     [20.75, 13.6651], [20.4567, 13.8097], [20.147, 13.9148], [19.8263, 13.9786], [19.5, 14],
     [11, 14], [11, 15.2], [9, 15.2], [9, 14], [0, 14],
     [0, 0]]
  # treadmill out of the south wall
  - [[3, 0], [3.8, 0], [3.8, 2], [3, 2], [3, 0]]
  # treadmill out of the south wall
  - [[4.7, 0], [5.5, 0], [5.5, 2], [4.7, 2], [4.7, 0]]
  # treadmill out of the south wall
  - [[6.4, 0], [7.2, 0], [7.2, 2], [6.4, 2], [6.4, 0]]
  # treadmill out of the south wall
  - [[8.1, 0], [8.9, 0], [8.9, 2], [8.1, 2], [8.1, 0]]
  # treadmill out of the south wall
  - [[9.8, 0], [10.6, 0], [10.6, 2], [9.8, 2], [9.8, 0]]
  # rowing machine 0.3 m off the south wall
  - [[13, 0.3], [15.2, 0.3], [15.2, 0.9], [13, 0.9], [13, 0.3]]
  # rowing machine 0.3 m off the south wall
  - [[15.8, 0.3], [18, 0.3], [18, 0.9], [15.8, 0.9], [15.8, 0.3]]
  # cable machine against the east wall
  - [[21.2, 7], [22, 7], [22, 9], [21.2, 9], [21.2, 7]]
  # weight rack 0.5 m off the north wall
  - [[13, 12.7], [16, 12.7], [16, 13.5], [13, 13.5], [13, 12.7]]
  # dumbbell rack against the north wall
  - [[4, 13.4], [7, 13.4], [7, 14], [4, 14], [4, 13.4]]
  # stacked boxes against the west wall
  - [[0, 9.5], [0.6, 9.5], [0.6, 11], [0, 11], [0, 9.5]]
  # benches and a squat rack in the middle
  - [[6, 5], [8, 5], [8, 6], [6, 6], [6, 5]]
  - [[12, 6], [14, 6], [14, 7], [12, 7], [12, 6]]
  - [[8.5, 8.5], [10.5, 8.5], [10.5, 10.2], [8.5, 10.2], [8.5, 8.5]]
circles:
  - {center: [20.9, 5], radius: 0.3}   # round pillar 0.8 m off the east wall
  - {center: [2.3, 7], radius: 0.3}   # column 2 m off the west wall
start: {x_m: 1.3, y_m: 0.8, yaw_deg: 0}
side: right
