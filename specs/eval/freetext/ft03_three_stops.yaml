# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft03_three_stops
instruction: Robot_1 has to make three stops. First it goes to the pharmacy. Next it stops at the pet
  shop. Finally it ends at the packing station.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F(t1_2 & F t1_3))
  t1_1: F health_r1
  t1_2: F pet_r1
  t1_3: F packing_r1
