# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv03_keeps_away
instruction: Robot_1 heads to electronics while keeping away from the outdoor area, then goes to the checkout.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: '!outdoor_r1 U electronics_r1'
  t1_2: F packing_r1
