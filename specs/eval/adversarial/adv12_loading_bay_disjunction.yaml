# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv12_loading_bay_disjunction
instruction: Robot_1 goes to packing, then ends at the electronics section or the loading bay.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F packing_r1
  t1_2: F electronics_r1 | F dock_r1
