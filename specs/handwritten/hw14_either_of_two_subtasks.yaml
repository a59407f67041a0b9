# Hand-written outside the sampler's shapes (multi-task policy holdout).
name: hw14_either_of_two_subtasks
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t
nodes:
  t: F t1 | F t2
  t1: F(grocery_r1 & F dock_r1)
  t2: F(grocery_r2 & F dock_r2)
