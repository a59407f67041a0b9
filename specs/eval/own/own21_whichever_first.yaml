# Gold spec of an evaluation case (hltl_env.nl, specs/eval/README.md); outline beside it.
name: own21_whichever_first
instruction: Robot_1 checks the furniture and electronics sections, whichever first. Robot_2 checks the
  grocery section and after that the pet section. The two robots are independent of each other.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F t1_1 & F t1_2
  t1_1: F t1_1_1 & F t1_1_2
  t1_1_1: F furniture_r1
  t1_1_2: F electronics_r1
  t1_2: F(t1_2_1 & F t1_2_2)
  t1_2_1: F grocery_r2
  t1_2_2: F pet_r2
