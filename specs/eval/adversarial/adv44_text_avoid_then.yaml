# Gold spec of an adversarial evaluation case (specs/eval/README.md); free text: the instruction beside it.
name: adv44_text_avoid_then
instruction: Robot_2 must go to the furniture section without entering the electronics section, and then
  go back to the dock.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: '!electronics_r2 U furniture_r2'
  t1_2: F dock_r2
