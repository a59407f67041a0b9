# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft30_stages_wait_then_either
instruction: The work has two stages. In the first stage, Robot_1 waits in the electronics section until
  Robot_2 arrives, and then they carry a television to the packing area together. In the second stage,
  either Robot_1 or Robot_2 goes to the garden centre, and Robot_2 collects pet food.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F(t1_1_1 & F t1_1_2)
  t1_1_1: F(electronics_r1 & !electronics_r2 & (electronics_r1 U (electronics_r1 & electronics_r2)))
  t1_1_2: F(packing_r1 & packing_r2)
  t1_2: F t1_2_1 & F t1_2_2
  t1_2_1: F outdoor_r1 | F outdoor_r2
  t1_2_2: F pet_r2
