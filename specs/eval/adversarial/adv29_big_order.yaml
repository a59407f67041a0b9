# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv29_big_order
instruction: Robot_1 brings electronics to packing. Independently Robot_2 and Robot_3 go to the garden
  section and, when both are there, go to packing together.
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
  t1: F t1_1 & F t1_2
  t1_1: F(t1_1_1 & F t1_1_2)
  t1_1_1: F electronics_r1
  t1_1_2: F packing_r1
  t1_2: F(t1_2_1 & F t1_2_3) & F(t1_2_2 & F t1_2_3)
  t1_2_1: F outdoor_r2
  t1_2_2: F outdoor_r3
  t1_2_3: F(packing_r2 & packing_r3)
