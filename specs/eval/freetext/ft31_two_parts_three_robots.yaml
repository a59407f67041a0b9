# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft31_two_parts_three_robots
instruction: The job has two parts. In the first part, Robot_1 gets furniture, Robot_2 gets electronics
  and Robot_3 gets groceries; the order does not matter. In the second part, Robot_1 takes everything
  to the packing zone, and Robot_2 and Robot_3 return to the dock.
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
  t1_1: F t1_1_1 & F t1_1_2 & F t1_1_3
  t1_1_1: F furniture_r1
  t1_1_2: F electronics_r2
  t1_1_3: F grocery_r3
  t1_2: F t1_2_1 & F t1_2_2
  t1_2_1: F packing_r1
  t1_2_2: F dock_r2 & F dock_r3
