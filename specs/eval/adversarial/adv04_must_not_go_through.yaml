# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv04_must_not_go_through
instruction: Robot_1 visits the grocery section, then goes to packing without going through the health
  section.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F grocery_r1
  t1_2: '!health_r1 U packing_r1'
