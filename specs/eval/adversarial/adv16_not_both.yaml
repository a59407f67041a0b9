# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv16_not_both
instruction: Robot_1 fetches one gift, from electronics or from outdoor, not both.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: (!t1_2 U (t1_1 & !t1_2)) | (!t1_1 U (t1_2 & !t1_1))
  t1_1: F electronics_r1
  t1_2: F outdoor_r1
