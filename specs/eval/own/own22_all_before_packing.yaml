# Gold spec of an evaluation case (hltl_env.nl, specs/eval/README.md); outline beside it.
name: own22_all_before_packing
instruction: Robot_1 buys food (grocery and pet sections) and home goods (furniture and electronics),
  each group in any order, and goes to the packing zone only when all of it is bought.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_3) & F(t1_2 & F t1_3)
  t1_1: F t1_1_1 & F t1_1_2
  t1_1_1: F grocery_r1
  t1_1_2: F pet_r1
  t1_2: F t1_2_1 & F t1_2_2
  t1_2_1: F furniture_r1
  t1_2_2: F electronics_r1
  t1_3: F packing_r1
