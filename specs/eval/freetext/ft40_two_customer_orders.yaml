# Gold spec of a free-text evaluation case (specs/eval/freetext/README.md); the instruction is
# the .txt beside it, written before the reader was changed.
name: ft40_two_customer_orders
instruction: Three robots are tasked with collecting items for two customers. The first order is handled
  by Robot_1 and Robot_2. Robot_1 collects groceries and Robot_2 collects medicine, in any order. The
  second order is handled by Robot_3, which first picks up a television in the electronics section and
  then collects pet supplies. The two orders can be prepared in either order. When both orders are ready,
  all three robots meet at the packing area.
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
  t1: F(t1_1 & F t1_3) & F(t1_2 & F t1_3)
  t1_1: F t1_1_1 & F t1_1_2
  t1_1_1: F grocery_r1
  t1_1_2: F health_r2
  t1_2: F(t1_2_1 & F t1_2_2)
  t1_2_1: F electronics_r3
  t1_2_2: F pet_r3
  t1_3: F(packing_r1 & packing_r2 & packing_r3)
