# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv06_never_same_time
instruction: Both robots drop their items at the packing area, but they must never be there at the same
  time.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: (!(packing_r1 & packing_r2) U (t1_1 & !(packing_r1 & packing_r2))) & (!(packing_r1 & packing_r2)
    U (t1_2 & !(packing_r1 & packing_r2)))
  t1_1: F packing_r1
  t1_2: F packing_r2
