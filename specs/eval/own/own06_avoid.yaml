# Gold spec of an evaluation case (hltl_env.nl, specs/eval/README.md); outline beside it.
name: own06_avoid
instruction: Robot_1 must get to the furniture section without passing through the pet area, and then
  go to packing.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: '!pet_r1 U furniture_r1'
  t1_2: F packing_r1
