# Followed on the LEFT (side: left): a school corridor 3.2 m wide and 48 m long, closed
# by doors at both ends, with a 2.8 m x 14 m side corridor off its north wall; the robot
# goes clockwise round the whole outline, out along one wall and back along the other.
# Banks of lockers 0.38 m deep on both walls (fronts 2.44 m apart, 2.04 m in the side
# corridor), classroom doors in 1.8 m x 0.3 m recesses between the banks, double doors
# in 0.2 m recesses at the ends, a drinking fountain and a fire-extinguisher cabinet.
# Held-out world for judging wall followers (benchmarks/heldout2/README.md): frozen; do
# not tune on it, do not run it before the controller is final.
name: school_corridor
description: "Left-wall loop: school corridor with a side corridor, banks of lockers and recessed classroom doors"
walls:
  # the corridors' outline, door recesses
  - [[0, 0], [13.1, 0], [13.1, -0.3], [14.9, -0.3], [14.9, 0],
     [28, 0], [28, -0.3], [29.8, -0.3], [29.8, 0], [43.6, 0],
     [43.6, -0.3], [45.4, -0.3], [45.4, 0], [48, 0], [48, 0.4],
     [48.2, 0.4], [48.2, 2.8], [48, 2.8], [48, 3.2], [35.3, 3.2],
     [35.3, 3.5], [33.5, 3.5], [33.5, 3.2], [32.8, 3.2], [32.8, 13],
     [33.1, 13], [33.1, 14.8], [32.8, 14.8], [32.8, 17.2], [32.2, 17.2],
     [32.2, 17.4], [30.6, 17.4], [30.6, 17.2], [30, 17.2], [30, 5.8],
     [29.7, 5.8], [29.7, 4], [30, 4], [30, 3.2], [13.4, 3.2],
     [13.4, 3.5], [11.6, 3.5], [11.6, 3.2], [0, 3.2], [0, 2.5],
     [-0.2, 2.5], [-0.2, 0.7], [0, 0.7], [0, 0]]
  # banks of lockers
  - [[4, 0], [12, 0], [12, 0.38], [4, 0.38], [4, 0]]
  - [[16, 0], [24, 0], [24, 0.38], [16, 0.38], [16, 0]]
  - [[34, 0], [42, 0], [42, 0.38], [34, 0.38], [34, 0]]
  - [[3, 2.82], [11, 2.82], [11, 3.2], [3, 3.2], [3, 2.82]]
  - [[14, 2.82], [27, 2.82], [27, 3.2], [14, 3.2], [14, 2.82]]
  - [[36, 2.82], [45, 2.82], [45, 3.2], [36, 3.2], [36, 2.82]]
  - [[32.42, 5], [32.8, 5], [32.8, 12], [32.42, 12], [32.42, 5]]
  - [[30, 6.5], [30.38, 6.5], [30.38, 13], [30, 13], [30, 6.5]]
  # drinking fountain and fire-extinguisher cabinet
  - [[25.5, 0], [26, 0], [26, 0.35], [25.5, 0.35], [25.5, 0]]
  - [[46, 2.98], [46.6, 2.98], [46.6, 3.2], [46, 3.2], [46, 2.98]]
start: {x_m: 2.5, y_m: 0.8, yaw_deg: 180}
side: left
