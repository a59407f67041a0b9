# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft20_which_of_the_two
instruction: Someone has to fetch a bag of dog food from the pet shop. It does not matter which of the
  two robots does it. Afterwards Robot_1 goes to the checkout.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F pet_r1 | F pet_r2
  t1_2: F packing_r1
