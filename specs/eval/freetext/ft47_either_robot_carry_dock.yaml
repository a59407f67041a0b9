# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft47_either_robot_carry_dock
instruction: One of the robots, Robot_1 or Robot_2, has to bring medicine to the checkout and then return
  to the dock. It does not matter which one.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F t1_1 | F t1_2
  t1_1: F(t1_1_1 & F t1_1_2)
  t1_1_1: F(health_r1 & F packing_r1)
  t1_1_2: F dock_r1
  t1_2: F(t1_2_1 & F t1_2_2)
  t1_2_1: F(health_r2 & F packing_r2)
  t1_2_2: F dock_r2
