# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft46_the_robot_two_jobs
instruction: The robot has two jobs to do, one after the other. For the first job it goes to the tech
  section and then to the pet shop. For the second job it takes the produce to the packing station and
  then goes back to the docking zone.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F(t1_1_1 & F t1_1_2)
  t1_1_1: F electronics_r1
  t1_1_2: F pet_r1
  t1_2: F(t1_2_1 & F t1_2_2)
  t1_2_1: F(grocery_r1 & F packing_r1)
  t1_2_2: F dock_r1
