# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft10_two_errands_never_pet
instruction: Robot_1 has two errands. First, it collects groceries and medicine in any order. Then it
  takes them to the checkout and then goes back to the dock. It must never enter the pet section.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: '!pet_r1 U (t1_1 & !pet_r1 & (!pet_r1 U (t1_2 & !pet_r1)))'
  t1_1: F t1_1_1 & F t1_1_2
  t1_1_1: F grocery_r1
  t1_1_2: F health_r1
  t1_2: F(t1_2_1 & F t1_2_2)
  t1_2_1: F packing_r1
  t1_2_2: F dock_r1
