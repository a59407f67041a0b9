# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv22_stay_out_until
instruction: Robot_2 goes to packing; Robot_1 goes there too but must stay out of packing until Robot_2
  is done.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: (!packing_r1 U t1_1) & F t1_2
  t1_1: F packing_r2
  t1_2: F packing_r1
