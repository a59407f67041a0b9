# Hand-written outside the sampler's shapes (multi-task policy holdout).
name: hw19_either_and_avoid
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
  r3:
    start: dock
root: t
nodes:
  t: F t1 & F t2
  t1: F health_r1 | F health_r3
  t2: '!packing_r2 U pet_r2'
