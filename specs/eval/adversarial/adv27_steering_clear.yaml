# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv27_steering_clear
instruction: Robot_1 goes to the outdoor section steering clear of health, then returns to the dock.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: '!health_r1 U outdoor_r1'
  t1_2: F dock_r1
