# Gold spec of an adversarial evaluation case (specs/eval/README.md); outline beside it.
name: adv25_exclusive_pickup
instruction: Exactly one of Robot_1 and Robot_2 picks up the parcel in electronics; Robot_3 waits for
  that, goes to electronics and carries it to the loading bay.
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
  t1: F(t1_1 & F(t1_2 & F t1_3))
  t1_1: (!t1_1_2 U (t1_1_1 & !t1_1_2)) | (!t1_1_1 U (t1_1_2 & !t1_1_1))
  t1_1_1: F electronics_r1
  t1_1_2: F electronics_r2
  t1_2: F electronics_r3
  t1_3: F dock_r3
