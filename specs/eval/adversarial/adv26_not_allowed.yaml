# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv26_not_allowed
instruction: Robot_2 reaches the pet section without entering the grocery section, then goes to packing.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: '!grocery_r2 U pet_r2'
  t1_2: F packing_r2
