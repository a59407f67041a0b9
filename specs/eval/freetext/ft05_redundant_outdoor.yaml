# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft05_redundant_outdoor
instruction: Three robots work in the store. Robot_1 collects medicine and electronics in any order. Robot_2
  or Robot_3 picks up outdoor products and then takes them to the loading bay. It does not matter which
  of the two does it.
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
  t1: F t1_1 & F t1_2 & (F t1_3 | F t1_4)
  t1_1: F health_r1
  t1_2: F electronics_r1
  t1_3: F(t1_3_1 & F t1_3_2)
  t1_3_1: F outdoor_r2
  t1_3_2: F dock_r2
  t1_4: F(t1_4_1 & F t1_4_2)
  t1_4_1: F outdoor_r3
  t1_4_2: F dock_r3
