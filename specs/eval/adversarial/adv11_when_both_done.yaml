# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv11_when_both_done
instruction: Robot_1 gets pet supplies and Robot_2 groceries; when both are done Robot_3 goes to the packing
  zone.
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
  t1: F(t1_1 & F t1_3) & F(t1_2 & F t1_3)
  t1_1: F pet_r1
  t1_2: F grocery_r2
  t1_3: F packing_r3
