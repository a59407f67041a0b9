# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv14_otherwise
instruction: Robot_1 goes to the health section; after that it goes to packing, or otherwise to the dock.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F health_r1
  t1_2: F packing_r1 | F dock_r1
