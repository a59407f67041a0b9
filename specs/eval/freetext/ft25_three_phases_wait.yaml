# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft25_three_phases_wait
instruction: The task has three phases. In phase one, Robot_1 collects groceries and Robot_2 collects
  medicine, in either order. In phase two, Robot_3 goes to the packing area and waits there until Robot_1
  arrives, while Robot_2 goes back to the dock. In phase three, Robot_1 returns to the dock and Robot_3
  goes to the garden centre.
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
  t1: F(t1_1 & F(t1_2 & F t1_3))
  t1_1: F t1_1_1 & F t1_1_2
  t1_1_1: F grocery_r1
  t1_1_2: F health_r2
  t1_2: F t1_2_1 & F t1_2_2
  t1_2_1: F(packing_r3 & !packing_r1 & (packing_r3 U (packing_r3 & packing_r1)))
  t1_2_2: F dock_r2
  t1_3: F t1_3_1 & F t1_3_2
  t1_3_1: F dock_r1
  t1_3_2: F outdoor_r3
