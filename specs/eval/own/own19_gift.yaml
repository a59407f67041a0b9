# Gold spec of an evaluation case (hltl_env.nl, specs/eval/README.md); outline beside it.
name: own19_gift
instruction: Robot_1 gets a gift from either the electronics or the outdoor section and brings it to the
  packing area. After that, Robot_2 takes the gift from the packing area back to the dock.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F(t1_1_1 & F t1_1_2)
  t1_1_1: F electronics_r1 | F outdoor_r1
  t1_1_2: F packing_r1
  t1_2: F(t1_2_1 & F t1_2_2)
  t1_2_1: F packing_r2
  t1_2_2: F dock_r2
