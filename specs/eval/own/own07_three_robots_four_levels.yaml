# Gold spec of an evaluation case (hltl_env.nl, specs/eval/README.md); outline beside it.
name: own07_three_robots_four_levels
instruction: 'Restock the store. Robot_1 gathers food: first the grocery section, then the pet section.
  Robot_2 gathers home items from the furniture and electronics sections, in any order. The two can work
  in any order. When both are done, Robot_3 packs the goods in the packing area.'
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
  t1: F(t1_1 & F t1_2)
  t1_1: F t1_1_1 & F t1_1_2
  t1_1_1: F(t1_1_1_1 & F t1_1_1_2)
  t1_1_1_1: F grocery_r1
  t1_1_1_2: F pet_r1
  t1_1_2: F t1_1_2_1 & F t1_1_2_2
  t1_1_2_1: F furniture_r2
  t1_1_2_2: F electronics_r2
  t1_2: F packing_r3
