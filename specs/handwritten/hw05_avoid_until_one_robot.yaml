# Hand-written outside the sampler's shapes (multi-task policy holdout).
name: hw05_avoid_until_one_robot
map: supermarket
agents:
  r1:
    start: dock
root: t
nodes:
  t: (!pet_r1 U grocery_r1) & F pet_r1
