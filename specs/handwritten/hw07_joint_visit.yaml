# Hand-written outside the sampler's shapes (multi-task policy holdout).
name: hw07_joint_visit
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t
nodes:
  t: F(packing_r1 & packing_r2)
