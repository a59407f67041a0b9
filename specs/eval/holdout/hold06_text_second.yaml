# Gold spec of a held-out evaluation case (specs/eval/README.md); free text: the instruction beside it.
name: hold06_text_second
instruction: First Robot_1 picks up medicine. Second, it takes it to the checkout.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F health_r1
  t1_2: F packing_r1
