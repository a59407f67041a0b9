# Hand-written outside the sampler's shapes (multi-task policy holdout).
name: hw03_any_order_one_node
map: supermarket
agents:
  r1:
    start: dock
root: t
nodes:
  t: F grocery_r1 & F outdoor_r1 & F pet_r1
