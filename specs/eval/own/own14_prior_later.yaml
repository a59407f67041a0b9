# Gold spec of an evaluation case (hltl_env.nl, specs/eval/README.md); outline beside it.
name: own14_prior_later
instruction: 'Robot_1 has three errands: the outdoor area comes prior to electronics, and the packing
  zone comes later than electronics.'
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F(t1_2 & F t1_3))
  t1_1: F outdoor_r1
  t1_2: F electronics_r1
  t1_3: F packing_r1
