# Gold spec of an evaluation case (hltl_env.nl, specs/eval/README.md); outline beside it.
name: own11_meet
instruction: Robot_1 and Robot_2 should meet in the outdoor section at the same time, and afterwards Robot_2
  goes to packing.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F(outdoor_r1 & outdoor_r2)
  t1_2: F packing_r2
