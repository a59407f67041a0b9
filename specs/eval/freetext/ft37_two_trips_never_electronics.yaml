# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft37_two_trips_never_electronics
instruction: Robot_1 makes two trips. On the first trip it checks the pet section twice and then goes
  to the packing area. On the second trip it goes to the furniture section and then returns to the dock.
  It must never enter the electronics section.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: '!electronics_r1 U (t1_1 & !electronics_r1 & (!electronics_r1 U (t1_2 & !electronics_r1)))'
  t1_1: F(t1_1_1 & F t1_1_2)
  t1_1_1: F(pet_r1 & F(!pet_r1 & F pet_r1))
  t1_1_2: F packing_r1
  t1_2: F(t1_2_1 & F t1_2_2)
  t1_2_1: F furniture_r1
  t1_2_2: F dock_r1
