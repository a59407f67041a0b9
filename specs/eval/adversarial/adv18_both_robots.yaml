# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv18_both_robots
instruction: Both robots go to packing; then Robot_1 goes back to the dock.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F packing_r1 & F packing_r2
  t1_2: F dock_r1
