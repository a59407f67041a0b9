# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft34_sofa_paper_style
instruction: Several robots are asked to move a sofa. Robot_1 goes to the furniture section and remains
  there until Robot_3 arrives. Once Robot_3 is there, the two of them lift the sofa together there. Then
  Robot_3 carries it to the packing area, and after that it returns to the dock. Meanwhile, Robot_2 collects
  some appliances.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
  r3:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F(t1_2 & F(t1_3 & F t1_4))) & F t1_5
  t1_1: F(furniture_r1 & !furniture_r3 & (furniture_r1 U (furniture_r1 & furniture_r3)))
  t1_2: F(furniture_r1 & furniture_r3)
  t1_3: F packing_r3
  t1_4: F dock_r3
  t1_5: F electronics_r2
