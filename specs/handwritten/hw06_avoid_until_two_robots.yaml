# Hand-written outside the sampler's shapes (multi-task policy holdout).
name: hw06_avoid_until_two_robots
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t
nodes:
  t: (!furniture_r2 U health_r1) & F furniture_r2
