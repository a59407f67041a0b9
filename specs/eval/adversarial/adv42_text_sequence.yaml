# Gold spec of an adversarial evaluation case (specs/eval/README.md); free text: the instruction beside it.
name: adv42_text_sequence
instruction: Robot_1 goes to the grocery section. Then it goes to the pharmacy. Finally, it returns to
  the loading bay.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F(t1_2 & F t1_3))
  t1_1: F grocery_r1
  t1_2: F health_r1
  t1_3: F dock_r1
