# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv02_dont_enter
instruction: Robot_2 goes to the pharmacy without entering the grocery section, then returns to the dock.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: '!grocery_r2 U health_r2'
  t1_2: F dock_r2
