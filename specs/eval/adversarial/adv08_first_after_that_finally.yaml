# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv08_first_after_that_finally
instruction: First Robot_1 goes to the grocery section, after that to the pharmacy, and finally to the
  checkout.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F(t1_2 & F t1_3))
  t1_1: F grocery_r1
  t1_2: F health_r1
  t1_3: F packing_r1
