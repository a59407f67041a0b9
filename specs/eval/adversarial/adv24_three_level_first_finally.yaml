# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv24_three_level_first_finally
instruction: Robot_1 collects food (grocery first, then pet) while Robot_2 collects home items; finally
  both meet at packing.
map: supermarket
agents:
  r1:
    start: dock
  r2:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_3) & F(t1_2 & F t1_3)
  t1_1: F(t1_1_1 & F t1_1_2)
  t1_1_1: F grocery_r1
  t1_1_2: F pet_r1
  t1_2: F t1_2_1 & F t1_2_2
  t1_2_1: F furniture_r2
  t1_2_2: F electronics_r2
  t1_3: F(packing_r1 & packing_r2)
