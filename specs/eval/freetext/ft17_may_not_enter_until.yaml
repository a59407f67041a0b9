# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft17_may_not_enter_until
instruction: Robot_3 takes the outdoor goods to the packing station. Robot_1 goes to the packing station
  as well, but it may not enter it until Robot_3 has finished. Meanwhile, Robot_2 fetches a television
  from the electronics section.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
  r3:
    start: dock
root: t1
nodes:
  t1: (!packing_r1 U t1_1) & F t1_2 & F t1_3
  t1_1: F(outdoor_r3 & F packing_r3)
  t1_2: F packing_r1
  t1_3: F electronics_r2
