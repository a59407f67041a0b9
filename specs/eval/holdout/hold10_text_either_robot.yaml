# Gold spec of a held-out evaluation case (specs/eval/README.md); free text: the instruction beside it.
name: hold10_text_either_robot
instruction: Either Robot_1 or Robot_2 should fetch the medicine.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F t1_1
  t1_1: F health_r1 | F health_r2
