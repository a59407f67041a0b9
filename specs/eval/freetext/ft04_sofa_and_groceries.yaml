# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft04_sofa_and_groceries
instruction: 'Two things happen at once. Robot_1 and Robot_3 move a sofa: Robot_1 goes to the furniture
  section and waits there until Robot_3 arrives, then the two of them carry the sofa to the checkout together.
  Meanwhile Robot_2 fetches groceries and after that medicine.'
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
  t1: F t1_1 & F t1_2
  t1_1: F(t1_1_1 & F t1_1_2)
  t1_1_1: F(furniture_r1 & !furniture_r3 & (furniture_r1 U (furniture_r1 & furniture_r3)))
  t1_1_2: F(packing_r1 & packing_r3)
  t1_2: F(t1_2_1 & F t1_2_2)
  t1_2_1: F grocery_r2
  t1_2_2: F health_r2
