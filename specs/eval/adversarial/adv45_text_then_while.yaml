# Gold spec of an adversarial evaluation case (specs/eval/README.md); free text: the instruction beside it.
name: adv45_text_then_while
instruction: Robot_3 visits the garden section and then the checkout, while Robot_1 goes to the pharmacy.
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
  t1: F(t1_1 & F t1_2) & F t1_3
  t1_1: F outdoor_r3
  t1_2: F packing_r3
  t1_3: F health_r1
