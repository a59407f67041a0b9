# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft36_stages_meet_and_wait
instruction: The delivery has two stages. In the first stage, Robot_1 and Robot_2 meet in the pet shop,
  and Robot_3 waits in the garden centre until Robot_2 arrives. Once both are done, Robot_2 and Robot_3
  carry the goods to the checkout together, and Robot_1 returns to the dock.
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
  t1_1_1: F(pet_r1 & pet_r2)
  t1_1_2: F(outdoor_r3 & !outdoor_r2 & (outdoor_r3 U (outdoor_r3 & outdoor_r2)))
  t1_2: F t1_2_1 & F t1_2_2
  t1_2_1: F(packing_r2 & packing_r3)
  t1_2_2: F dock_r1
