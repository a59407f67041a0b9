# Gold spec of an evaluation case (hltl_env.nl, specs/eval/README.md); outline beside it.
name: own02_any_order_then_pack
instruction: Robot_1 needs electronics, furniture and outdoor goods, in whatever order is convenient.
  Once everything is collected, it brings the items to the packing zone.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F t1_1_1 & F t1_1_2 & F t1_1_3
  t1_1_1: F electronics_r1
  t1_1_2: F furniture_r1
  t1_1_3: F outdoor_r1
  t1_2: F packing_r1
