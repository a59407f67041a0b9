# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft01_two_phases_collect_pack
instruction: The job has two phases. In the first phase, Robot_1 collects groceries and Robot_2 collects
  pet food, in either order. In the second phase, Robot_1 takes everything to the checkout and Robot_2
  returns to the dock.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F t1_1_1 & F t1_1_2
  t1_1_1: F grocery_r1
  t1_1_2: F pet_r2
  t1_2: F t1_2_1 & F t1_2_2
  t1_2_1: F packing_r1
  t1_2_2: F dock_r2
