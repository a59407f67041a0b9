# Gold spec of an evaluation case (hltl_env.nl, specs/eval/README.md); outline beside it.
name: own09_redundant_pair
instruction: Robot_1 delivers electronics to the packing area. Robot_2 and Robot_3 both fetch pet supplies
  and bring them to the packing area; one of them succeeding is enough.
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
  t1: F t1_1 & (F t1_2 | F t1_3)
  t1_1: F(t1_1_1 & F t1_1_2)
  t1_1_1: F electronics_r1
  t1_1_2: F packing_r1
  t1_2: F(t1_2_1 & F t1_2_2)
  t1_2_1: F pet_r2
  t1_2_2: F packing_r2
  t1_3: F(t1_3_1 & F t1_3_2)
  t1_3_1: F pet_r3
  t1_3_2: F packing_r3
