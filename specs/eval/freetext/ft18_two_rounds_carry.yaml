# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft18_two_rounds_carry
instruction: The work is done in two rounds. In the first round, Robot_1 takes the medicine to the checkout
  while Robot_2 takes the groceries to the checkout. In the second round, Robot_1 takes electronics to
  the checkout and Robot_2 takes pet food there. In each round the two robots can go in either order.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F t1_1_1 & F t1_1_2
  t1_1_1: F(health_r1 & F packing_r1)
  t1_1_2: F(grocery_r2 & F packing_r2)
  t1_2: F t1_2_1 & F t1_2_2
  t1_2_1: F(electronics_r1 & F packing_r1)
  t1_2_2: F(pet_r2 & F packing_r2)
