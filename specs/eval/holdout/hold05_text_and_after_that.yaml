# Gold spec of a held-out evaluation case (specs/eval/README.md); free text: the instruction beside it.
name: hold05_text_and_after_that
instruction: Robot_2 goes to the electronics section and after that Robot_1 goes to the electronics section
  too.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F electronics_r2
  t1_2: F electronics_r1
