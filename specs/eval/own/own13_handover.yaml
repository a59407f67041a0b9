# Gold spec of an evaluation case (hltl_env.nl, specs/eval/README.md); outline beside it.
name: own13_handover
instruction: Robot_1 goes to the pet area and then the grocery area. Only when Robot_1 is done does Robot_2
  take everything to the packing area and then to the dock.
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
  t1_1_1: F pet_r1
  t1_1_2: F grocery_r1
  t1_2: F(t1_2_1 & F t1_2_2)
  t1_2_1: F packing_r2
  t1_2_2: F dock_r2
