# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv07_global_never
instruction: Robot_1 collects groceries and electronics in any order and must never enter the pet section.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: (!pet_r1 U (t1_1 & !pet_r1)) & (!pet_r1 U (t1_2 & !pet_r1))
  t1_1: F grocery_r1
  t1_2: F electronics_r1
