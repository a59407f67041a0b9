# Gold spec of a held-out evaluation case (specs/eval/README.md); outline beside it.
name: hold02_on_the_way
instruction: On its way to the electronics section Robot_1 stops at the pharmacy.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F t1_1
  t1_1: F(health_r1 & F electronics_r1)
