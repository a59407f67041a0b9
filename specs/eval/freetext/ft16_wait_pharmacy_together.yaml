# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft16_wait_pharmacy_together
instruction: Robot_2 goes to the pharmacy and stays there until Robot_1 arrives. When Robot_1 gets there,
  they pick up the medicine together. Then Robot_1 takes it to the checkout.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F(t1_2 & F t1_3))
  t1_1: F(health_r2 & !health_r1 & (health_r2 U (health_r2 & health_r1)))
  t1_2: F(health_r1 & health_r2)
  t1_3: F packing_r1
