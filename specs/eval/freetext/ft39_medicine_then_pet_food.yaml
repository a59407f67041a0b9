# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft39_medicine_then_pet_food
instruction: Robot_1 takes the medicine to the checkout. After that, it brings pet food to the checkout
  as well. Finally it returns to the docking area.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F(t1_2 & F t1_3))
  t1_1: F(health_r1 & F packing_r1)
  t1_2: F(pet_r1 & F packing_r1)
  t1_3: F dock_r1
