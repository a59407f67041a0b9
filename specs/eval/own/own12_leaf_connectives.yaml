# Gold spec of an evaluation case (hltl_env.nl, specs/eval/README.md); outline beside it.
name: own12_leaf_connectives
instruction: Robot_1 should visit the grocery and then the health section, and separately check either
  electronics or furniture; the two errands can happen in any order.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F t1_1 & F t1_2
  t1_1: F(grocery_r1 & F health_r1)
  t1_2: F electronics_r1 | F furniture_r1
