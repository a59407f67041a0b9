# Gold spec of a held-out evaluation case (specs/eval/README.md); outline beside it.
name: hold14_from_dock_to
instruction: Robot_2 moves goods from the dock to the furniture section and then returns to the dock.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F(dock_r2 & F furniture_r2)
  t1_2: F dock_r2
