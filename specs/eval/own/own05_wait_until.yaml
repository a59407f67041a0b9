# Gold spec of an evaluation case (hltl_env.nl, specs/eval/README.md); outline beside it.
name: own05_wait_until
instruction: Robot_2 goes to the electronics area and waits there until Robot_1 arrives; then the two
  of them lift a TV together. Afterwards Robot_1 brings the TV to the packing zone.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F t1_1_1 & F(t1_1_2 & F t1_1_3)
  t1_1_1: F(electronics_r2 & !electronics_r1 & (electronics_r2 U (electronics_r2 & electronics_r1)))
  t1_1_2: F electronics_r1
  t1_1_3: F(electronics_r1 & electronics_r2)
  t1_2: F packing_r1
