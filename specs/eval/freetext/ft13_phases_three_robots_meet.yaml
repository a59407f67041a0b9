# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft13_phases_three_robots_meet
instruction: The order is prepared in two phases. In the first phase, Robot_1 fetches pharmaceuticals,
  Robot_2 fetches groceries and Robot_3 fetches pet supplies; these can happen in any order. Once the
  first phase is done, all three robots meet at the packing zone, and then Robot_3 returns to the dock.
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
  t1: F(t1_1 & F t1_2)
  t1_1: F t1_1_1 & F t1_1_2 & F t1_1_3
  t1_1_1: F health_r1
  t1_1_2: F grocery_r2
  t1_1_3: F pet_r3
  t1_2: F(t1_2_1 & F t1_2_2)
  t1_2_1: F(packing_r1 & packing_r2 & packing_r3)
  t1_2_2: F dock_r3
