# Gold spec of an evaluation case (hltl_env.nl, specs/eval/README.md); outline beside it.
name: own24_two_orders_four_levels
instruction: Prepare two orders in parallel. Robot_1 collects order A from the electronics and outdoor
  areas in any order and then brings it to the packing zone. Robot_2 collects order B from the pet area
  and then the health area, and then brings it to the packing zone.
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
  t1_1_1: F t1_1_1_1 & F t1_1_1_2
  t1_1_1_1: F electronics_r1
  t1_1_1_2: F outdoor_r1
  t1_1_2: F packing_r1
  t1_2: F(t1_2_1 & F t1_2_2)
  t1_2_1: F(t1_2_1_1 & F t1_2_1_2)
  t1_2_1_1: F pet_r2
  t1_2_1_2: F health_r2
  t1_2_2: F packing_r2
