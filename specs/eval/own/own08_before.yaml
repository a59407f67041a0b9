# Gold spec of an evaluation case (hltl_env.nl, specs/eval/README.md); outline beside it.
name: own08_before
instruction: Before going to the packing area, Robot_1 has to visit both the health and the grocery sections.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_3) & F(t1_2 & F t1_3)
  t1_1: F health_r1
  t1_2: F grocery_r1
  t1_3: F packing_r1
