# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv17_in_either_order
instruction: Robot_2 visits furniture and electronics in either order.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F t1_1 & F t1_2
  t1_1: F furniture_r2
  t1_2: F electronics_r2
