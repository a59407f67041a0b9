# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft32_two_parts_next_finally
instruction: Robot_1's job has two parts. In the first part it visits the outdoor section and the furniture
  section, in either order. In the second part it goes to the electronics section, next to the packing
  area, and finally back to the dock.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F t1_1_1 & F t1_1_2
  t1_1_1: F outdoor_r1
  t1_1_2: F furniture_r1
  t1_2: F(t1_2_1 & F(t1_2_2 & F t1_2_3))
  t1_2_1: F electronics_r1
  t1_2_2: F packing_r1
  t1_2_3: F dock_r1
