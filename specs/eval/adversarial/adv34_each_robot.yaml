# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv34_each_robot
instruction: Robot_1 goes to packing; then each robot returns to the dock.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F packing_r1
  t1_2: F dock_r1 & F dock_r2
