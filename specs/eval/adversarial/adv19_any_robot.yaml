# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv19_any_robot
instruction: Any robot inspects the health section; afterwards Robot_2 goes to packing.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F health_r1 | F health_r2
  t1_2: F packing_r2
