# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft11_lamp_as_soon_as
instruction: The lamp job has two steps. In the first step, Robot_2 picks up a lamp in the furniture section
  and Robot_1 picks up a bulb in the electronics section, in either order. As soon as both are done, Robot_1
  goes to the furniture section and then takes the lamp to the checkout.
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
  t1_1_1: F furniture_r2
  t1_1_2: F electronics_r1
  t1_2: F(t1_2_1 & F t1_2_2)
  t1_2_1: F furniture_r1
  t1_2_2: F packing_r1
