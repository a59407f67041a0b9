# Gold spec of a held-out evaluation case (specs/eval/README.md); outline beside it.
name: hold03_do_not_go_near
instruction: Robot_1 picks up a chair in furniture without going near the pet section, then goes to packing.
map: supermarket
agents:
  r1:
    start: dock
root: t1
nodes:
  t1: F(t1_1 & F t1_2)
  t1_1: '!pet_r1 U furniture_r1'
  t1_2: F packing_r1
