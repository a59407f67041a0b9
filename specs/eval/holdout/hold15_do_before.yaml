# Gold spec of a held-out evaluation case (specs/eval/README.md); outline beside it.
name: hold15_do_before
instruction: Robot_1 visits health before outdoor.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_2 & F t1_1)
  t1_1: F outdoor_r1
  t1_2: F health_r1
