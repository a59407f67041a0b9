# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft08_stay_out_until_done
instruction: Robot_1 brings the pet food to the packing area. Robot_2 also goes to the packing area, but
  it must stay out of the packing area until Robot_1 is done.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: (!packing_r2 U t1_1) & F t1_2
  t1_1: F(pet_r1 & F packing_r1)
  t1_2: F packing_r2
