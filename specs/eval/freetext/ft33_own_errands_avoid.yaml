# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft33_own_errands_avoid
instruction: Each robot has its own errand. Robot_1 goes to the drugstore section and then to the checkout.
  Robot_2 must reach the pet section without going through the grocery section, and then it goes back
  to the dock. The two errands are independent.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F t1_1 & F t1_2
  t1_1: F(t1_1_1 & F t1_1_2)
  t1_1_1: F health_r1
  t1_1_2: F packing_r1
  t1_2: F(t1_2_1 & F t1_2_2)
  t1_2_1: '!grocery_r2 U pet_r2'
  t1_2_2: F dock_r2
