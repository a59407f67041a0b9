# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft19_either_place_then_dock
instruction: Robot_1 should pick up either a tent from the garden section or a desk from the furniture
  section. After that it brings the item to the loading dock.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F outdoor_r1 | F furniture_r1
  t1_2: F dock_r1
