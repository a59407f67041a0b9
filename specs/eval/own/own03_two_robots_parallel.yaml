# Gold spec of an evaluation case (hltl_env.nl, specs/eval/README.md); outline beside it.
name: own03_two_robots_parallel
instruction: Robot_1 and Robot_2 work at the same time. Robot_1 picks up medicine and then groceries before
  taking them to the packing area. Robot_2 fetches pet supplies and then electronics, and also ends at
  the packing area.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F t1_1 & F t1_2
  t1_1: F(t1_1_1 & F(t1_1_2 & F t1_1_3))
  t1_1_1: F health_r1
  t1_1_2: F grocery_r1
  t1_1_3: F packing_r1
  t1_2: F(t1_2_1 & F(t1_2_2 & F t1_2_3))
  t1_2_1: F pet_r2
  t1_2_2: F electronics_r2
  t1_2_3: F packing_r2
