# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft29_they_both_first
instruction: Robot_1 and Robot_2 start at the dock. They both go to the fresh food section first. After
  that, Robot_1 takes the groceries to the checkout and Robot_2 goes to the pharmacy.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2) & F(t1_1 & F t1_3)
  t1_1: F grocery_r1 & F grocery_r2
  t1_2: F packing_r1
  t1_3: F health_r2
