# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv41_relay_three_level
instruction: Robot_1 goes to health and after that to packing. Robot_2 has to wait for Robot_1 to finish,
  then goes to packing and next to the loading bay.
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
  t1_1_1: F health_r1
  t1_1_2: F packing_r1
  t1_2: F(t1_2_1 & F t1_2_2)
  t1_2_1: F packing_r2
  t1_2_2: F dock_r2
