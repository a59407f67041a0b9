# Gold spec of an evaluation case (hltl_env.nl, specs/eval/README.md); outline beside it.
name: own01_sequence
instruction: Robot_1 should first go to the grocery section, then visit the pet aisle, and finally return
  to the dock.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F(t1_2 & F t1_3))
  t1_1: F grocery_r1
  t1_2: F pet_r1
  t1_3: F dock_r1
