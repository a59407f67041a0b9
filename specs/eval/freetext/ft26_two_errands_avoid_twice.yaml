# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft26_two_errands_avoid_twice
instruction: Two errands must be done, in either order. Robot_1 collects pet food, avoiding the grocery
  section, and then takes it to the packing area. Robot_2 goes to the furniture section twice and then
  to the checkout.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F t1_1 & F t1_2
  t1_1: F(t1_1_1 & F t1_1_2)
  t1_1_1: '!grocery_r1 U pet_r1'
  t1_1_2: F packing_r1
  t1_2: F(t1_2_1 & F t1_2_2)
  t1_2_1: F(furniture_r2 & F(!furniture_r2 & F furniture_r2))
  t1_2_2: F packing_r2
