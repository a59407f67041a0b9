# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft23_same_time_before_that
instruction: Robot_1 and Robot_2 must be in the garden centre at the same time. Before that, Robot_1 collects
  pet supplies.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F pet_r1
  t1_2: F(outdoor_r1 & outdoor_r2)
