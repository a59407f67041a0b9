# Gold spec of a held-out evaluation case (specs/eval/README.md); outline beside it.
name: hold07_waits_until_comes
instruction: Robot_1 waits at the packing area until Robot_2 comes; Robot_2 goes to the packing area.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F t1_1 & F t1_2
  t1_1: F(packing_r1 & !packing_r2 & (packing_r1 U (packing_r1 & packing_r2)))
  t1_2: F packing_r2
