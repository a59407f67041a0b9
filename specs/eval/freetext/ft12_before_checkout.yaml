# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft12_before_checkout
instruction: Before it goes to the checkout, Robot_1 must pick up a phone charger in the electronics section
  and dog food in the pet section. It can get those two in either order.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_3) & F(t1_2 & F t1_3)
  t1_1: F electronics_r1
  t1_2: F pet_r1
  t1_3: F packing_r1
