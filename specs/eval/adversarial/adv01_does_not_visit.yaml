# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv01_does_not_visit
instruction: Robot_1 goes to the furniture section without visiting the pet area, then brings the sofa
  to packing.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: '!pet_r1 U furniture_r1'
  t1_2: F packing_r1
