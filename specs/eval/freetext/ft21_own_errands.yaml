# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft21_own_errands
instruction: Each of the three robots has its own errand, and the errands can be done in any order. Robot_1
  goes to the grocery section and then to the checkout. Robot_2 visits the furniture section and then
  the electronics section. Robot_3 picks up garden tools and after that returns to the docking zone.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
  r3:
    start: dock
root: t1
nodes:
  t1: F t1_1 & F t1_2 & F t1_3
  t1_1: F(t1_1_1 & F t1_1_2)
  t1_1_1: F grocery_r1
  t1_1_2: F packing_r1
  t1_2: F(t1_2_1 & F t1_2_2)
  t1_2_1: F furniture_r2
  t1_2_2: F electronics_r2
  t1_3: F(t1_3_1 & F t1_3_2)
  t1_3_1: F outdoor_r3
  t1_3_2: F dock_r3
