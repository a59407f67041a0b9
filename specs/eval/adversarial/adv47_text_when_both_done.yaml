# Gold spec of an adversarial evaluation case (specs/eval/README.md); free text: the instruction beside it.
name: adv47_text_when_both_done
instruction: Robot_1 collects outdoor products and Robot_2 collects electronics, in either order. When
  both are done, Robot_3 goes to the loading bay.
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
  t1: F(t1_1 & F t1_3) & F(t1_2 & F t1_3)
  t1_1: F outdoor_r1
  t1_2: F electronics_r2
  t1_3: F dock_r3
