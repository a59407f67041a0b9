# Role version of opp_task3.yaml for the published allocation experiments: 6 robots of
# 3 types (2 each); each designated robot of the original is a role the planner fills with a
# robot of that role's type (one role = one robot). Same tree and formulas, with <region>_rK
# renamed to <region>_<role>; the sentence each formula stands for is commented in
# specs/opp_task3.yaml (activation semantics, docs/semantics.md).
name: opp_task3_roles
instruction: >-
  Three robots are tasked with retrieving items from a market. Robot_1 is responsible for
  collecting medicine, groceries, electronics, and pet supplies. These items can be gathered in
  any sequence. Once Robot_1 has secured all the necessary items, it will proceed to the packing
  area before heading to the docking zone. On the other hand, Robot_2 and Robot_3 operate under a
  redundant configuration. This means that the task is considered successfully completed if
  either Robot_2 or Robot_3 finishes all assigned tasks. However, both must actually attempt the
  task. Their assignment is to first acquire outdoor products, then move to the packing area, and
  finally proceed to the docking area.
map: supermarket
agents:
  r1: {start: dock, type: picker}
  r2: {start: dock, type: picker}
  r3: {start: dock, type: carrier}
  r4: {start: dock, type: carrier}
  r5: {start: dock, type: helper}
  r6: {start: dock, type: helper}
roles:
  a: {type: picker}
  b: {type: carrier}
  c: {type: helper}
root: t1
nodes:
  t1: "F t1_1 & (F t1_2 | F t1_3) & F outdoor_b & F outdoor_c"
  t1_1: >-
    F(t1_1_1 & F(t1_1_5 & F t1_1_6)) & F(t1_1_2 & F(t1_1_5 & F t1_1_6))
    & F(t1_1_3 & F(t1_1_5 & F t1_1_6)) & F(t1_1_4 & F(t1_1_5 & F t1_1_6))
  t1_1_1: "F health_a"
  t1_1_2: "F grocery_a"
  t1_1_3: "F electronics_a"
  t1_1_4: "F pet_a"
  t1_1_5: "F packing_a"
  t1_1_6: "F dock_a"
  t1_2: "F(t1_2_1 & F(t1_2_2 & F t1_2_3))"
  t1_2_1: "F outdoor_b"
  t1_2_2: "F packing_b"
  t1_2_3: "F dock_b"
  t1_3: "F(t1_3_1 & F(t1_3_2 & F t1_3_3))"
  t1_3_1: "F outdoor_c"
  t1_3_2: "F packing_c"
  t1_3_3: "F dock_c"
