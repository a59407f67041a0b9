# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft43_restock_two_phases
instruction: Robot_1 and Robot_2 restock the shop in two phases. In the first phase, they both go to the
  garden centre, and then Robot_1 visits the furniture section. In the second phase, Robot_2 takes the
  electronics to the packing zone while Robot_1 goes back to the dock.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F(t1_1_1 & F t1_1_2)
  t1_1_1: F outdoor_r1 & F outdoor_r2
  t1_1_2: F furniture_r1
  t1_2: F t1_2_1 & F t1_2_2
  t1_2_1: F(electronics_r2 & F packing_r2)
  t1_2_2: F dock_r1
