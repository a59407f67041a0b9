# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv38_simultaneously_allowed
instruction: Robot_1 gets groceries avoiding pets, then packs; Robot_2 gets electronics, then packs; the
  two may run simultaneously.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F t1_1 & F t1_2
  t1_1: F(t1_1_1 & F t1_1_2)
  t1_1_1: '!pet_r1 U grocery_r1'
  t1_1_2: F packing_r1
  t1_2: F(t1_2_1 & F t1_2_2)
  t1_2_1: F electronics_r2
  t1_2_2: F packing_r2
