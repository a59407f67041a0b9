# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv10_wait_for
instruction: Robot_1 takes the goods to packing; Robot_2 waits for that, picks them up there and goes
  to the dock.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F(t1_2 & F t1_3))
  t1_1: F packing_r1
  t1_2: F packing_r2
  t1_3: F dock_r2
