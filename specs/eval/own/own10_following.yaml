# Gold spec of an evaluation case (hltl_env.nl, specs/eval/README.md); outline beside it.
name: own10_following
instruction: 'Robot_1 first picks up garden items in the outdoor area, followed by a chair from furniture.
  Afterwards it delivers them: packing zone first, then back to the docking area.'
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F(t1_1_1 & F t1_1_2)
  t1_1_1: F outdoor_r1
  t1_1_2: F furniture_r1
  t1_2: F(t1_2_1 & F t1_2_2)
  t1_2_1: F packing_r1
  t1_2_2: F dock_r1
