# A workshop, 16 m x 10 m, drawn turned by 23 degrees so that no wall is on an axis;
# followed anticlockwise on its walls (right). The north-west corner is cut at 45
# degrees; pallets 0.3 m and 0.6 m off the south wall with 0.6 m between them, a roller
# door in a 0.5 m recess in the east wall, gas cylinders 0.4 m off the east wall, a
# workbench against the north wall and a drill press 0.8 m off it (all gone round), a
# steel column 1.8 m off the west wall (passed between), a machine in the middle.
# Held-out world for judging wall followers (benchmarks/heldout4/README.md): frozen; do
# not tune on it, do not run it before the controller is final.
name: workshop_pallets
description: "Workshop turned 23 degrees: pallets 0.3 and 0.6 m off the wall, gas cylinders, a cut corner"
walls:
  # workshop: the north-west corner cut at 45 degrees, the roller door recess in the east wall
  - [[0, 0], [14.7281, 6.2517], [13.5559, 9.0132], [14.0161, 9.2086], [12.8439, 11.9701],
     [12.3837, 11.7747], [10.8208, 15.4567], [-1.1458, 10.3772], [-2.7351, 6.4435], [0, 0]]
  # pallet 0.3 m off the south wall
  - [[2.6443, 1.4483], [3.7489, 1.9172], [3.4363, 2.6536], [2.3317, 2.1847], [2.6443, 1.4483]]
  # pallet 0.3 m off the south wall
  - [[4.3012, 2.1517], [5.4058, 2.6205], [5.0932, 3.3569], [3.9886, 2.8881], [4.3012, 2.1517]]
  # pallet stack 0.6 m off the south wall
  - [[8.0501, 4.0689], [9.1547, 4.5378], [8.8421, 5.2742], [7.7375, 4.8053], [8.0501, 4.0689]]
  # workbench against the north wall
  - [[2.8097, 11.2958], [6.4918, 12.8587], [6.2182, 13.5031], [2.5362, 11.9402], [2.8097, 11.2958]]
  # drill press 0.8 m off the north wall
  - [[7.5546, 12.6581], [8.0149, 12.8535], [7.8195, 13.3137], [7.3593, 13.1183], [7.5546, 12.6581]]
  # machine in the middle
  - [[3.9601, 6.0264], [7.6421, 7.5893], [6.8607, 9.4303], [3.1786, 7.8674], [3.9601, 6.0264]]
circles:
  - {center: [11.1236, 13.4126], radius: 0.12}   # gas cylinder 0.4 m off the east wall
  - {center: [11.0063, 13.6887], radius: 0.12}   # gas cylinder 0.4 m off the east wall
  - {center: [0.4274, 3.9837], radius: 0.15}   # steel column 1.8 m off the west wall
start: {x_m: 1.0682, y_m: 1.3225, yaw_deg: 23}
side: right
