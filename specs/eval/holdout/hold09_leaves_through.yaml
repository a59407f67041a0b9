# Gold spec of a held-out evaluation case (specs/eval/README.md); outline beside it.
name: hold09_leaves_through
instruction: Robot_1 checks the health section and then leaves through the loading bay.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F health_r1
  t1_2: F dock_r1
