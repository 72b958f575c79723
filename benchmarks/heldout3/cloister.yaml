# A cloister: a walk about 3.5 m wide round a 22 m square garth, followed on the LEFT
# (side: left), anticlockwise, on the garth side: the arcade, 14 round 0.6 m columns a
# side with 0.85 m between them (0.8 m to the square corner piers), so the followed
# wall is a row of columns the lidar sees through; on the north side they stand on a
# 0.3 m dwarf wall. The corner piers are outer corners. Doors in recesses and benches
# on the outer wall, a well head in the garth.
# Held-out world for judging wall followers (benchmarks/heldout3/README.md): frozen; do
# not tune on it, do not run it before the controller is final.
name: cloister
description: "Left-wall loop round a cloister garth: an arcade of columns 0.85 m apart, corner piers, a dwarf wall"
walls:
  # the outer wall of the cloister walk, with doors in 0.3 m recesses
  - [[0, 0], [14, 0], [14, -0.3], [15.6, -0.3], [15.6, 0],
     [30, 0], [30, 30], [16, 30], [16, 30.3], [14, 30.3],
     [14, 30], [0, 30], [0, 16], [-0.3, 16], [-0.3, 14.4],
     [0, 14.4], [0, 0]]
  # corner piers of the arcade
  - [[3.5, 3.5], [4.5, 3.5], [4.5, 4.5], [3.5, 4.5], [3.5, 3.5]]
  - [[25.5, 3.5], [26.5, 3.5], [26.5, 4.5], [25.5, 4.5], [25.5, 3.5]]
  - [[25.5, 25.5], [26.5, 25.5], [26.5, 26.5], [25.5, 26.5], [25.5, 25.5]]
  - [[3.5, 25.5], [4.5, 25.5], [4.5, 26.5], [3.5, 26.5], [3.5, 25.5]]
  # dwarf wall under the north arcade
  - [[4.5, 25.85], [25.5, 25.85], [25.5, 26.15], [4.5, 26.15], [4.5, 25.85]]
  # benches against the outer wall
  - [[8, 29.55], [10, 29.55], [10, 30], [8, 30], [8, 29.55]]
  - [[29.55, 8], [30, 8], [30, 10], [29.55, 10], [29.55, 8]]
circles:
  - {center: [5.6, 4], radius: 0.3}   # south arcade columns
  - {center: [7.0462, 4], radius: 0.3}
  - {center: [8.4923, 4], radius: 0.3}
  - {center: [9.9385, 4], radius: 0.3}
  - {center: [11.3846, 4], radius: 0.3}
  - {center: [12.8308, 4], radius: 0.3}
  - {center: [14.2769, 4], radius: 0.3}
  - {center: [15.7231, 4], radius: 0.3}
  - {center: [17.1692, 4], radius: 0.3}
  - {center: [18.6154, 4], radius: 0.3}
  - {center: [20.0615, 4], radius: 0.3}
  - {center: [21.5077, 4], radius: 0.3}
  - {center: [22.9538, 4], radius: 0.3}
  - {center: [24.4, 4], radius: 0.3}
  - {center: [26, 5.6], radius: 0.3}   # east arcade columns
  - {center: [26, 7.0462], radius: 0.3}
  - {center: [26, 8.4923], radius: 0.3}
  - {center: [26, 9.9385], radius: 0.3}
  - {center: [26, 11.3846], radius: 0.3}
  - {center: [26, 12.8308], radius: 0.3}
  - {center: [26, 14.2769], radius: 0.3}
  - {center: [26, 15.7231], radius: 0.3}
  - {center: [26, 17.1692], radius: 0.3}
  - {center: [26, 18.6154], radius: 0.3}
  - {center: [26, 20.0615], radius: 0.3}
  - {center: [26, 21.5077], radius: 0.3}
  - {center: [26, 22.9538], radius: 0.3}
  - {center: [26, 24.4], radius: 0.3}
  - {center: [5.6, 26], radius: 0.3}   # north arcade columns
  - {center: [7.0462, 26], radius: 0.3}
  - {center: [8.4923, 26], radius: 0.3}
  - {center: [9.9385, 26], radius: 0.3}
  - {center: [11.3846, 26], radius: 0.3}
  - {center: [12.8308, 26], radius: 0.3}
  - {center: [14.2769, 26], radius: 0.3}
  - {center: [15.7231, 26], radius: 0.3}
  - {center: [17.1692, 26], radius: 0.3}
  - {center: [18.6154, 26], radius: 0.3}
  - {center: [20.0615, 26], radius: 0.3}
  - {center: [21.5077, 26], radius: 0.3}
  - {center: [22.9538, 26], radius: 0.3}
  - {center: [24.4, 26], radius: 0.3}
  - {center: [4, 5.6], radius: 0.3}   # west arcade columns
  - {center: [4, 7.0462], radius: 0.3}
  - {center: [4, 8.4923], radius: 0.3}
  - {center: [4, 9.9385], radius: 0.3}
  - {center: [4, 11.3846], radius: 0.3}
  - {center: [4, 12.8308], radius: 0.3}
  - {center: [4, 14.2769], radius: 0.3}
  - {center: [4, 15.7231], radius: 0.3}
  - {center: [4, 17.1692], radius: 0.3}
  - {center: [4, 18.6154], radius: 0.3}
  - {center: [4, 20.0615], radius: 0.3}
  - {center: [4, 21.5077], radius: 0.3}
  - {center: [4, 22.9538], radius: 0.3}
  - {center: [4, 24.4], radius: 0.3}
  - {center: [15, 15], radius: 1}   # well head in the garth
start: {x_m: 4, y_m: 2.7, yaw_deg: 0}
side: left
