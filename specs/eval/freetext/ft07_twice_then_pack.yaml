# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft07_twice_then_pack
instruction: Robot_1 visits the grocery section twice. After that, it takes the groceries to the checkout.
  Finally, it returns to the docking area.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F(t1_2 & F t1_3))
  t1_1: F(grocery_r1 & F(!grocery_r1 & F grocery_r1))
  t1_2: F packing_r1
  t1_3: F dock_r1
