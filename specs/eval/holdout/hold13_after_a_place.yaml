# Gold spec of a held-out evaluation case (specs/eval/README.md); outline beside it.
name: hold13_after_a_place
instruction: Robot_1 goes to electronics, and only after that to packing.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F electronics_r1
  t1_2: F packing_r1
