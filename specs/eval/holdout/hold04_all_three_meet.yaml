# Gold spec of a held-out evaluation case (specs/eval/README.md); outline beside it.
name: hold04_all_three_meet
instruction: All three robots go to the outdoor section in any order and then meet at the checkout.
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
  t1_1: F t1_1_1 & F t1_1_2 & F t1_1_3
  t1_1_1: F outdoor_r1
  t1_1_2: F outdoor_r2
  t1_1_3: F outdoor_r3
  t1_2: F(packing_r1 & packing_r2 & packing_r3)
