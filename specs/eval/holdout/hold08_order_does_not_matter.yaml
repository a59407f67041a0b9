# Gold spec of a held-out evaluation case (specs/eval/README.md); outline beside it.
name: hold08_order_does_not_matter
instruction: Robot_3 gets pet food, a TV and garden tools; the order does not matter.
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
  t1: F t1_1 & F t1_2 & F t1_3
  t1_1: F pet_r3
  t1_2: F electronics_r3
  t1_3: F outdoor_r3
