# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv09_last
instruction: Robot_1 visits electronics and outdoor in any order and goes to packing last.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_3) & F(t1_2 & F t1_3)
  t1_1: F electronics_r1
  t1_2: F outdoor_r1
  t1_3: F packing_r1
