# Role version of opp_task2.yaml for the published allocation experiments: 6 robots of
# 3 types (2 each); each designated robot of the original is a role the planner fills with a
# robot of that role's type (one role = one robot). Same tree and formulas, with <region>_rK
# renamed to <region>_<role>; the sentence each formula stands for is commented in
# specs/opp_task2.yaml (activation semantics, docs/semantics.md).
name: opp_task2_roles
instruction: >-
  Robot_1 is tasked with collecting various items in a marketplace. The items include furniture,
  outdoor goods, pharmaceuticals, groceries, electronics, and pet supplies. After collecting all
  the necessary items, the robot will proceed to the packing zone and subsequently move to the
  docking area. Additionally, there is a specific sequence that must be followed when retrieving
  items. The robot will prioritize collecting furniture and outdoor goods first. Following this,
  it will focus on obtaining pharmaceutical and grocery items. Lastly, it will gather electronics
  and pet supplies.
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
root: t1
nodes:
  t1: "F(t1_1 & F(t1_2 & F t1_3))"
  t1_1: "F(t1_1_1 & F(t1_1_2 & F t1_1_3))"
  t1_1_1: "F t1_1_1_1 & F t1_1_1_2"
  t1_1_1_1: "F furniture_a"
  t1_1_1_2: "F outdoor_a"
  t1_1_2: "F t1_1_2_1 & F t1_1_2_2"
  t1_1_2_1: "F health_a"
  t1_1_2_2: "F grocery_a"
  t1_1_3: "F t1_1_3_1 & F t1_1_3_2"
  t1_1_3_1: "F electronics_a"
  t1_1_3_2: "F pet_a"
  t1_2: "F packing_a"
  t1_3: "F dock_a"
