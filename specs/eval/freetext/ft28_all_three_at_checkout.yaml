# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft28_all_three_at_checkout
instruction: Robot_3 picks up a monitor in the electronics section. Afterwards, Robot_1 and Robot_2 meet
  Robot_3 at the checkout. All three must be there at the same time.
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
  t1_1: F electronics_r3
  t1_2: F(packing_r1 & packing_r2 & packing_r3)
