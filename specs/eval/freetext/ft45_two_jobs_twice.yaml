# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft45_two_jobs_twice
instruction: There are two jobs. For the first job, Robot_2 visits the pharmacy twice and then goes to
  the checkout. For the second job, Robot_1 goes to the grocery section and the pet section in either
  order. The jobs are independent of each other.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F t1_1 & F t1_2
  t1_1: F(t1_1_1 & F t1_1_2)
  t1_1_1: F(health_r2 & F(!health_r2 & F health_r2))
  t1_1_2: F packing_r2
  t1_2: F t1_2_1 & F t1_2_2
  t1_2_1: F grocery_r1
  t1_2_2: F pet_r1
