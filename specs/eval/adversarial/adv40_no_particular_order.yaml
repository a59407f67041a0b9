# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv40_no_particular_order
instruction: Robot_3 checks the pet, outdoor and electronics sections in no particular order.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
  r3:
    start: dock
root: t1
nodes:
  t1: F t1_1 & F t1_2 & F t1_3
  t1_1: F pet_r3
  t1_2: F outdoor_r3
  t1_3: F electronics_r3
