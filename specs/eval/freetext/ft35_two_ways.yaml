# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft35_two_ways
instruction: There are two ways to get the order done. Robot_1 can collect both the electronics and the
  pet supplies, in either order. Alternatively, Robot_2 collects the electronics and Robot_3 collects
  the pet supplies. Either way is fine.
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
  t1: F t1_1 | F t1_2
  t1_1: F t1_1_1 & F t1_1_2
  t1_1_1: F electronics_r1
  t1_1_2: F pet_r1
  t1_2: F t1_2_1 & F t1_2_2
  t1_2_1: F electronics_r2
  t1_2_2: F pet_r3
