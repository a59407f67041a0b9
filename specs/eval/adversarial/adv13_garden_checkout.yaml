# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv13_garden_checkout
instruction: Robot_3 picks up plants in the garden section and brings them to the checkout area.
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
  t1: F(t1_1 & F t1_2)
  t1_1: F outdoor_r3
  t1_2: F packing_r3
