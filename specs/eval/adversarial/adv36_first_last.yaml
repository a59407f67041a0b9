# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv36_first_last
instruction: Robot_1 goes to the pharmacy first, then grocery and pet in any order, and to the checkout
  last.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F(t1_2 & F t1_4)) & F(t1_1 & F(t1_3 & F t1_4))
  t1_1: F health_r1
  t1_2: F grocery_r1
  t1_3: F pet_r1
  t1_4: F packing_r1
