# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv37_stays_until_shows_up
instruction: Robot_2 goes to furniture and stays there until Robot_1 shows up; then both carry the table
  to packing together.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F t1_1_1 & F t1_1_2
  t1_1_1: F(furniture_r2 & !furniture_r1 & (furniture_r2 U (furniture_r2 & furniture_r1)))
  t1_1_2: F furniture_r1
  t1_2: F(packing_r1 & packing_r2)
