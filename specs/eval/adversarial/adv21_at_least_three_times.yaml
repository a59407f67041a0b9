# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv21_at_least_three_times
instruction: Robot_2 goes to the grocery section at least 3 times and then returns to the loading bay.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F(grocery_r2 & F(!grocery_r2 & F(grocery_r2 & F(!grocery_r2 & F grocery_r2))))
  t1_2: F dock_r2
