# Hand-written outside the sampler's shapes (multi-task policy holdout).
name: hw18_third_robot_alone
map: supermarket
agents:
  r3:
    start: dock
root: t
nodes:
  t: F(pet_r3 & F(grocery_r3 & F dock_r3))
