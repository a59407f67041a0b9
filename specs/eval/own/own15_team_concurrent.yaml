# Gold spec of an evaluation case (hltl_env.nl, specs/eval/README.md); outline beside it.
name: own15_team_concurrent
instruction: Three robots collect at once. Robot_1 fetches medicine from the pharmacy and brings it to
  the packing zone; Robot_2 does the same with groceries and Robot_3 with outdoor products.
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
  t1: F t1_1 & F t1_2 & F t1_3
  t1_1: F(t1_1_1 & F t1_1_2)
  t1_1_1: F health_r1
  t1_1_2: F packing_r1
  t1_2: F(t1_2_1 & F t1_2_2)
  t1_2_1: F grocery_r2
  t1_2_2: F packing_r2
  t1_3: F(t1_3_1 & F t1_3_2)
  t1_3_1: F outdoor_r3
  t1_3_2: F packing_r3
