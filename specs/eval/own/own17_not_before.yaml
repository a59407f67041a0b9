# Gold spec of an evaluation case (hltl_env.nl, specs/eval/README.md); outline beside it.
name: own17_not_before
instruction: Robot_1 must not go to the packing area before it has been to the furniture section.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F furniture_r1
  t1_2: F packing_r1
