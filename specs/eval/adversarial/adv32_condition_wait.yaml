# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv32_condition_wait
instruction: Robot_1 fetches groceries; Robot_2 must wait until that is complete and then goes to the
  checkout.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F grocery_r1
  t1_2: F packing_r2
