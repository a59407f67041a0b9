# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft41_passive_either_robot
instruction: Robot_1 fetches furniture and then goes to the checkout. The garden tools are picked up by
  Robot_2 or Robot_3. It does not matter which of the two does it.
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
  t1_1: F furniture_r1
  t1_2: F packing_r1
  t1_3: F outdoor_r2 | F outdoor_r3
