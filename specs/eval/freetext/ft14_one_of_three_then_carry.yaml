# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft14_one_of_three_then_carry
instruction: There are two phases. In the first phase, one of the three robots goes to the garden centre
  and Robot_2 collects medicine, in any order. In the second phase, Robot_2 collects electronics and brings
  them to the checkout.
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
  t1_1: F t1_1_1 & F t1_1_2
  t1_1_1: F outdoor_r1 | F outdoor_r2 | F outdoor_r3
  t1_1_2: F health_r2
  t1_2: F(t1_2_1 & F t1_2_2)
  t1_2_1: F electronics_r2
  t1_2_2: F packing_r2
