# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv33_one_of_robots
instruction: One of the robots goes to the outdoor section; then Robot_3 goes to the dock.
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
  t1: F(t1_1 & F t1_2)
  t1_1: F outdoor_r1 | F outdoor_r2 | F outdoor_r3
  t1_2: F dock_r3
