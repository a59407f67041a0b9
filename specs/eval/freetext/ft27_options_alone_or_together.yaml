# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft27_options_alone_or_together
instruction: Robot_1 has two options. Either it collects pet food and then takes it to the checkout by
  itself, or it waits in the pet shop until Robot_2 arrives and then the two go to the checkout together.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F t1_1 | F t1_2
  t1_1: F(t1_1_1 & F t1_1_2)
  t1_1_1: F pet_r1
  t1_1_2: F packing_r1
  t1_2: F(t1_2_1 & F t1_2_2)
  t1_2_1: F(pet_r1 & !pet_r2 & (pet_r1 U (pet_r1 & pet_r2)))
  t1_2_2: F(packing_r1 & packing_r2)
