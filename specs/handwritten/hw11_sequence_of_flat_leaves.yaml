# Hand-written outside the sampler's shapes (multi-task policy holdout).
name: hw11_sequence_of_flat_leaves
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t
nodes:
  t: F(t1 & F t2)
  t1: F electronics_r1 & F furniture_r2
  t2: F(packing_r1 & F dock_r1)
