# Gold spec of an evaluation case (hltl_env.nl, specs/eval/README.md); outline beside it.
name: own18_kitchen_mapless
instruction: Put the cups on the shelf and the plates in the cupboard, in any order, and only then take
  the trash to the bin.
propositions:
  cups_shelf:
    description: the cups are on the shelf
  plates_cupboard:
    description: the plates are in the cupboard
  trash_bin:
    description: the trash is in the bin
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: F t1_1_1 & F t1_1_2
  t1_1_1: F cups_shelf
  t1_1_2: F plates_cupboard
  t1_2: F trash_bin
