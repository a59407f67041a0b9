# Gold spec of a held-out evaluation case (specs/eval/README.md); outline beside it.
name: hold11_note_orders_two_parents
instruction: Robot_1 goes to the checkout and then the dock; Robot_2 to furniture and then electronics;
  the two robots are independent.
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
  t1_1_1: F packing_r1
  t1_1_2: F dock_r1
  t1_2: F(t1_2_1 & F t1_2_2)
  t1_2_1: F furniture_r2
  t1_2_2: F electronics_r2
