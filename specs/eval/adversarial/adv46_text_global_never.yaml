# Gold spec of an adversarial evaluation case (specs/eval/README.md); free text: the instruction beside it.
name: adv46_text_global_never
instruction: Robot_2 fetches groceries twice, then goes to the checkout, but it must never enter the pet
  section.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: '!pet_r2 U (t1_1 & !pet_r2 & (!pet_r2 U (t1_2 & !pet_r2)))'
  t1_1: F(grocery_r2 & F(!grocery_r2 & F grocery_r2))
  t1_2: F packing_r2
