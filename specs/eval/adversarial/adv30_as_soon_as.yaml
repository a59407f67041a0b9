# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv30_as_soon_as
instruction: Robot_1 goes to packing; as soon as it is done, Robot_2 goes to packing.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F packing_r1
  t1_2: F packing_r2
