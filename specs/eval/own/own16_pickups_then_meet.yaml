# Gold spec of an evaluation case (hltl_env.nl, specs/eval/README.md); outline beside it.
name: own16_pickups_then_meet
instruction: Robot_1 picks up electronic items and Robot_2 picks up pet supplies, in either order. After
  both pickups they meet at the packing area.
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
  t1_1_1: F electronics_r1
  t1_1_2: F pet_r2
  t1_2: F(packing_r1 & packing_r2)
