# Order-picking task 3 with exactly the formulas of Table IV of the seed paper (Appendix C.C),
# read under the activation semantics: opp_task3.yaml without the root's "F outdoor_r2 &
# F outdoor_r3" (the instruction's "both must actually attempt the task", which Table IV drops).
# It exists to compare like for like with the published H-LTL v1 task 3 horizon (147.7), which
# was planned from these formulas: here only one of Robot_2 / Robot_3 has to visit outdoor.
# Use opp_task3.yaml for what the instruction says.
name: opp_task3_table4
instruction: >-
  Three robots are tasked with retrieving items from a market. Robot_1 is responsible for
  collecting medicine, groceries, electronics, and pet supplies. These items can be gathered in
  any sequence. Once Robot_1 has secured all the necessary items, it will proceed to the packing
  area before heading to the docking zone. On the other hand, Robot_2 and Robot_3 operate under a
  redundant configuration. This means that the task is considered successfully completed if either
  Robot_2 or Robot_3 finishes all assigned tasks. However, both must actually attempt the task.
  Their assignment is to first acquire outdoor products, then move to the packing area, and
  finally proceed to the docking area.
map: supermarket
agents:
  r1: {start: dock}
  r2: {start: dock}
  r3: {start: dock}
root: t1
nodes:
  # Table IV: "Task_1.1, Task_1.2, and Task_1.3 can execute in parallel, and either Task_1.2 or
  # Task_1.3 completing ensures the overall success of their shared objective."
  t1: "F t1_1 & (F t1_2 | F t1_3)"
  # Table IV: "Task_1.1.1, Task_1.1.2, Task_1.1.3, and Task_1.1.4 can execute in any order, but
  # Task_1.1.5 must occur after all these tasks are completed, followed by Task_1.1.6."
  # Instruction: "These items can be gathered in any sequence. Once Robot_1 has secured all the
  # necessary items, it will proceed to the packing area before heading to the docking zone."
  # The four items start at once; packing (then dock) starts only once all four are done -- one
  # chain per item, so a packing visit before that does not count and does not harm (no veto).
  t1_1: >-
    F(t1_1_1 & F(t1_1_5 & F t1_1_6)) & F(t1_1_2 & F(t1_1_5 & F t1_1_6))
    & F(t1_1_3 & F(t1_1_5 & F t1_1_6)) & F(t1_1_4 & F(t1_1_5 & F t1_1_6))
  t1_1_1: "F health_r1"          # medicine: the health section
  t1_1_2: "F grocery_r1"
  t1_1_3: "F electronics_r1"
  t1_1_4: "F pet_r1"
  t1_1_5: "F packing_r1"
  t1_1_6: "F dock_r1"            # starts after packing
  # Table IV: "Task_1.2.1 must be completed before Task_1.2.2 can start, and Task_1.2.2 must be
  # completed before Task_1.2.3 can start." (Task_1.3 likewise.) Instruction: "Their assignment
  # is to first acquire outdoor products, then move to the packing area, and finally proceed to
  # the docking area."
  t1_2: "F(t1_2_1 & F(t1_2_2 & F t1_2_3))"
  t1_2_1: "F outdoor_r2"
  t1_2_2: "F packing_r2"
  t1_2_3: "F dock_r2"
  t1_3: "F(t1_3_1 & F(t1_3_2 & F t1_3_3))"
  t1_3_1: "F outdoor_r3"
  t1_3_2: "F packing_r3"
  t1_3_3: "F dock_r3"
