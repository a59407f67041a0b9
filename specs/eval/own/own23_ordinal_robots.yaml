# Gold spec of an evaluation case (hltl_env.nl, specs/eval/README.md); outline beside it.
name: own23_ordinal_robots
instruction: The first robot goes to the health area. The second robot goes to the grocery area and then
  to the packing area. They do not depend on each other.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F t1_1 & F t1_2
  t1_1: F health_r1
  t1_2: F(grocery_r2 & F packing_r2)
