# Role version of opp_task1.yaml for the published allocation experiments: 6 robots of
# 3 types (2 each); each designated robot of the original is a role the planner fills with a
# robot of that role's type (one role = one robot). Same tree and formulas, with <region>_rK
# renamed to <region>_<role>; the sentence each formula stands for is commented in
# specs/opp_task1.yaml (activation semantics, docs/semantics.md).
name: opp_task1_roles
instruction: >-
  Several robots are tasked with finding, retrieving, and packing items within a market. Each
  robot is assigned specific responsibilities. Robot_1 is assigned to the furniture area, where
  they will remain until Robot_3 arrives to assist in retrieving furniture together. After
  successfully retrieving the furniture, Robot_3 will proceed to the packing area and then to the
  dock area. Meanwhile, after successfully retrieving the furniture, Robot_1 is instructed to
  proceed to the outdoor area and then to the pet area. After Robot_1 has collected the required
  items, it should head to the packing area and subsequently to the dock area. Robot_2 is
  responsible for visiting both the medicine area and the grocery area, it is important to note
  that Robot_2 must first locate the medicine area before moving on to the grocery area. After
  fetching the necessary items, Robot_2 is directed to make his way to the packing area and then
  proceed to the dock area.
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
  t1: "F(t1_1 & F t1_2) & F(t1_1 & F t1_3) & F t1_4"
  t1_1: "F t1_1_1 & F(t1_1_2 & F t1_1_3)"
  t1_1_1: "F(furniture_a & !furniture_c & (furniture_a U (furniture_a & furniture_c)))"
  t1_1_2: "F furniture_c"
  t1_1_3: "F(furniture_a & furniture_c)"
  t1_2: "F(t1_2_1 & F t1_2_2)"
  t1_2_1: "F packing_c"
  t1_2_2: "F dock_c"
  t1_3: "F(t1_3_1 & F(t1_3_2 & F(t1_3_3 & F t1_3_4)))"
  t1_3_1: "F outdoor_a"
  t1_3_2: "F pet_a"
  t1_3_3: "F packing_a"
  t1_3_4: "F dock_a"
  t1_4: "F(t1_4_1 & F(t1_4_2 & F(t1_4_3 & F t1_4_4)))"
  t1_4_1: "F health_b"
  t1_4_2: "F grocery_b"
  t1_4_3: "F packing_b"
  t1_4_4: "F dock_b"
