# Followed on the LEFT (side: left): clockwise round a regular octagonal hall (22 m
# across the flats, 9.1 m sides, 135-degree corners). Off its west side a 3 m x 6 m
# entrance vestibule closed by doors in a recess (a U-turn); in its north side a
# semicircular apse of 2.5 m radius in 0.3 m chords; in its east side a 1.8 m door
# recess; a display case flush against the south-west side, a bench 0.4 m off the
# north-east side and a round plinth at the south-east side. A 1.2 m column and four
# 0.3 m pillars stand in the middle, far from the wall.
# Held-out world for judging wall followers (benchmarks/heldout2/README.md): frozen; do
# not tune on it, do not run it before the controller is final.
name: octagon_hall
description: "Left-wall loop round an octagonal hall: 135-degree corners, a vestibule, a curved apse, a display case and a bench"
walls:
  # octagon, east door recess, north apse, west vestibule
  - [[11, -4.5563], [11, -0.9], [11.3, -0.9], [11.3, 0.9], [11, 0.9],
     [11, 4.5563], [4.5563, 11], [2.5, 11], [2.4818, 11.3013], [2.4274, 11.5983],
     [2.3375, 11.8865], [2.2136, 12.1618], [2.0575, 12.4202], [1.8713, 12.6578], [1.6578, 12.8713],
     [1.4202, 13.0575], [1.1618, 13.2136], [0.8865, 13.3375], [0.5983, 13.4274], [0.3013, 13.4818],
     [0, 13.5], [-0.3013, 13.4818], [-0.5983, 13.4274], [-0.8865, 13.3375], [-1.1618, 13.2136],
     [-1.4202, 13.0575], [-1.6578, 12.8713], [-1.8713, 12.6578], [-2.0575, 12.4202], [-2.2136, 12.1618],
     [-2.3375, 11.8865], [-2.4274, 11.5983], [-2.4818, 11.3013], [-2.5, 11], [-4.5563, 11],
     [-11, 4.5563], [-11, 1.5], [-17, 1.5], [-17, 0.5], [-17.2, 0.5],
     [-17.2, -0.5], [-17, -0.5], [-17, -1.5], [-11, -1.5], [-11, -4.5563],
     [-4.5563, -11], [4.5563, -11], [11, -4.5563]]
  # display case flush against the south-west side
  - [[-6.7882, -7.9196], [-7.9196, -6.7882], [-8.3439, -7.2125], [-7.2125, -8.3439], [-6.7882, -7.9196]]
  # bench 0.4 m off the north-east side
  - [[8.2024, 6.7882], [6.7882, 8.2024], [6.4347, 7.8489], [7.8489, 6.4347], [8.2024, 6.7882]]
circles:
  - {center: [7.4953, -7.4953], radius: 0.4}   # a plinth at the south-east side
  - {center: [0, 0], radius: 1.2}   # the middle: a column and four pillars
  - {center: [4.2426, 4.2426], radius: 0.3}
  - {center: [-4.2426, 4.2426], radius: 0.3}
  - {center: [-4.2426, -4.2426], radius: 0.3}
  - {center: [4.2426, -4.2426], radius: 0.3}
start: {x_m: 2.5, y_m: -10.2, yaw_deg: 180}
side: left
