# Hand-written outside the sampler's shapes (multi-task policy holdout).
name: hw16_mixed_order_one_node
map: supermarket
agents:
  r1:
    start: dock
root: t
nodes:
  t: F furniture_r1 & F electronics_r1 & F(packing_r1 & F dock_r1)
