# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv28_never_before
instruction: Robot_1 goes to grocery, and to packing, never before grocery.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F grocery_r1
  t1_2: F packing_r1
