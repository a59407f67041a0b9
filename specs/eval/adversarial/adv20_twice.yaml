# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv20_twice
instruction: Robot_1 visits the electronics section twice, then goes to the dock.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F(electronics_r1 & F(!electronics_r1 & F electronics_r1))
  t1_2: F dock_r1
