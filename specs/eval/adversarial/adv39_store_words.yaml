# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv39_store_words
instruction: Robot_1 goes to the produce section, then home furnishings, and ends at the loading dock.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F(t1_2 & F t1_3))
  t1_1: F grocery_r1
  t1_2: F furniture_r1
  t1_3: F dock_r1
