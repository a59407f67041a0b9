# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft15_three_steps_pairs
instruction: Robot_1 shops in three steps. First it visits the furniture and electronics sections, in
  any order. Next it visits the pet and grocery sections, again in any order. Finally it goes to the packing
  area and then back to the dock.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F(t1_2 & F t1_3))
  t1_1: F t1_1_1 & F t1_1_2
  t1_1_1: F furniture_r1
  t1_1_2: F electronics_r1
  t1_2: F t1_2_1 & F t1_2_2
  t1_2_1: F pet_r1
  t1_2_2: F grocery_r1
  t1_3: F(t1_3_1 & F t1_3_2)
  t1_3_1: F packing_r1
  t1_3_2: F dock_r1
