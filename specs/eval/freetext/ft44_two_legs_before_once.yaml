# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft44_two_legs_before_once
instruction: Robot_1's route has two legs. On the first leg, it goes to the garden centre before it visits
  the pet shop. On the second leg, once it is done with the pet shop, it visits the checkout and after
  that the docking area.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F(t1_1_1 & F t1_1_2)
  t1_1_1: F outdoor_r1
  t1_1_2: F pet_r1
  t1_2: F(t1_2_1 & F t1_2_2)
  t1_2_1: F packing_r1
  t1_2_2: F dock_r1
