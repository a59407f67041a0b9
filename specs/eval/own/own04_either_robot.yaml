# Gold spec of an evaluation case (hltl_env.nl, specs/eval/README.md); outline beside it.
name: own04_either_robot
instruction: Either Robot_1 or Robot_2 should check the health section; it does not matter which one of
  them does it.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F t1_1 | F t1_2
  t1_1: F health_r1
  t1_2: F health_r2
