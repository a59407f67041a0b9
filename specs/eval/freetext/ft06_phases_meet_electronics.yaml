# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft06_phases_meet_electronics
instruction: The job has two phases. In the first phase Robot_1 collects groceries and then medicine.
  In the second phase Robot_1 and Robot_2 meet in the electronics section, and after that Robot_2 goes
  back to the dock.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F(t1_1_1 & F t1_1_2)
  t1_1_1: F grocery_r1
  t1_1_2: F health_r1
  t1_2: F(t1_2_1 & F t1_2_2)
  t1_2_1: F(electronics_r1 & electronics_r2)
  t1_2_2: F dock_r2
