# Gold spec of an evaluation case (hltl_env.nl, specs/eval/README.md); outline beside it.
name: own20_enumerated_route
instruction: Robot_1 visits the grocery section, then health, then outdoor, and finally returns to the
  dock.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F(t1_2 & F(t1_3 & F t1_4)))
  t1_1: F grocery_r1
  t1_2: F health_r1
  t1_3: F outdoor_r1
  t1_4: F dock_r1
