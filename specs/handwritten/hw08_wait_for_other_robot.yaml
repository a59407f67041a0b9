# Hand-written outside the sampler's shapes (multi-task policy holdout).
name: hw08_wait_for_other_robot
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t
nodes:
  t: F(grocery_r1 & F pet_r2)
