# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft48_after_picked_up_meanwhile
instruction: Robot_2 goes to the checkout after it has picked up groceries and pet food. It may collect
  those two in either order. Robot_1 meanwhile visits the furniture section twice.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_3) & F(t1_2 & F t1_3) & F t1_4
  t1_1: F grocery_r2
  t1_2: F pet_r2
  t1_3: F packing_r2
  t1_4: F(furniture_r1 & F(!furniture_r1 & F furniture_r1))
