# Gold spec of a held-out evaluation case (specs/eval/README.md); free text: the instruction beside it.
name: hold16_text_both_then
instruction: Robot_1 and Robot_2 both go to the grocery section, then Robot_1 returns to the dock.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F grocery_r1 & F grocery_r2
  t1_2: F dock_r1
