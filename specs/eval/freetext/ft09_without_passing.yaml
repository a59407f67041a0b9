# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft09_without_passing
instruction: Robot_1 goes to the electronics section without passing through the furniture section. Then
  it goes to the checkout.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: '!furniture_r1 U electronics_r1'
  t1_2: F packing_r1
