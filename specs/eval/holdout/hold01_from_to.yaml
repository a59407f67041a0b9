# Gold spec of a held-out evaluation case (specs/eval/README.md); outline beside it.
name: hold01_from_to
instruction: Robot_2 brings snacks from the grocery section to the checkout, and afterwards goes back
  to the loading bay.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F(grocery_r2 & F packing_r2)
  t1_2: F dock_r2
