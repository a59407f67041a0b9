# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft42_each_returns
instruction: Robot_1 goes to the pet section, Robot_2 to the grocery section and Robot_3 to the pharmacy,
  in no particular order. Afterwards, each robot returns to the dock.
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
  t1: F(t1_1 & F t1_4) & F(t1_2 & F t1_4) & F(t1_3 & F t1_4)
  t1_1: F pet_r1
  t1_2: F grocery_r2
  t1_3: F health_r3
  t1_4: F dock_r1 & F dock_r2 & F dock_r3
