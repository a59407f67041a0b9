# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv15_exactly_one
instruction: Exactly one of the two robots checks the pet section.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: (!t1_2 U (t1_1 & !t1_2)) | (!t1_1 U (t1_2 & !t1_1))
  t1_1: F pet_r1
  t1_2: F pet_r2
