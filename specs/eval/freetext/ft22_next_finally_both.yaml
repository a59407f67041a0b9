# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft22_next_finally_both
instruction: Robot_2 goes to the electronics section. Next, Robot_1 goes to the pharmacy. Finally, both
  robots head to the packing area.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F(t1_2 & F t1_3))
  t1_1: F electronics_r2
  t1_2: F health_r1
  t1_3: F packing_r1 & F packing_r2
