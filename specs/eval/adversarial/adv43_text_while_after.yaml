# Gold spec of an adversarial evaluation case (specs/eval/README.md); free text: the instruction beside it.
name: adv43_text_while_after
instruction: Robot_1 picks up electronics while Robot_2 collects pet supplies. After that, both robots
  go to the packing area.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_3) & F(t1_2 & F t1_3)
  t1_1: F electronics_r1
  t1_2: F pet_r2
  t1_3: F packing_r1 & F packing_r2
