# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft38_waits_in_furniture
instruction: Robot_1 waits in furniture until Robot_3 arrives. Then Robot_3 heads to the checkout and
  Robot_1 goes to the garden centre, in either order. Robot_2 is not needed for this job.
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
  t1: F(t1_1 & F t1_2) & F(t1_1 & F t1_3)
  t1_1: F(furniture_r1 & !furniture_r3 & (furniture_r1 U (furniture_r1 & furniture_r3)))
  t1_2: F packing_r3
  t1_3: F outdoor_r1
