# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv05_paren_not_through
instruction: Robot_2 drives to the garden section, not through the pet area, and then to the loading bay.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: '!pet_r2 U outdoor_r2'
  t1_2: F dock_r2
