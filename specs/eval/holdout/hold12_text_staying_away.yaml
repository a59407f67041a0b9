# Gold spec of a held-out evaluation case (specs/eval/README.md); free text: the instruction beside it.
name: hold12_text_staying_away
instruction: Robot_3 collects outdoor products, staying away from the pet section, and then takes them
  to the packing area.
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
  t1_1: '!pet_r3 U outdoor_r3'
  t1_2: F packing_r3
