# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv23_after_never
instruction: Robot_1 goes to grocery, then health, then packing; after grocery it never returns to grocery.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & X(!grocery_r1 U (t1_2 & !grocery_r1 & (!grocery_r1 U (t1_3 & !grocery_r1)))))
  t1_1: F grocery_r1
  t1_2: F health_r1
  t1_3: F packing_r1
