# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv35_two_times
instruction: Robot_2 goes to packing two times and then parks at the loading bay.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F(packing_r2 & F(!packing_r2 & F packing_r2))
  t1_2: F dock_r2
