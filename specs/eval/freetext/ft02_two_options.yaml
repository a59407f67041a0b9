# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft02_two_options
instruction: Robot_1 has two options. It can pick up electronics and then bring them to the checkout.
  Or it can go to the furniture section first and then to the garden centre. Either option completes the
  order.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F t1_1 | F t1_2
  t1_1: F(t1_1_1 & F t1_1_2)
  t1_1_1: F electronics_r1
  t1_1_2: F packing_r1
  t1_2: F(t1_2_1 & F t1_2_2)
  t1_2_1: F furniture_r1
  t1_2_2: F outdoor_r1
