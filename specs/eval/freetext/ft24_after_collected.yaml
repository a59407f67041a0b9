# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft24_after_collected
instruction: After Robot_1 has collected the electronics, it goes to the furniture section. Then it takes
  everything to the checkout.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F(t1_2 & F t1_3))
  t1_1: F electronics_r1
  t1_2: F furniture_r1
  t1_3: F packing_r1
