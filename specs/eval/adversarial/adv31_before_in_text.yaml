# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv31_before_in_text
instruction: Robot_1 goes to furniture before going to electronics.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F furniture_r1
  t1_2: F electronics_r1
