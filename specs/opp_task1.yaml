# Order-picking task 1 of the seed paper (Appendix C.A). Tree and levels as in GPT-4's HTN (Fig. 9);
# each node's formula follows the task-wise description of Table II unless the instruction says
# otherwise. Composite propositions (child ids) are completion events, true at one letter only
# (DESIGN.md section 5), which fixes the idioms used below:
#   "A, then B"         F(A & F B)
#   "in any order"      F A & F B
#   "go back to dock"   F(!dock_rX & F dock_rX)   -- robots start in the dock, so a plain
#                       F dock_rX would be done at reset, before the tasks it must follow.
name: opp_task1
instruction: >-
  Several robots are tasked with finding, retrieving, and packing items within a market. Each robot
  is assigned specific responsibilities. Robot_1 is assigned to the furniture area, where they will
  remain until Robot_3 arrives to assist in retrieving furniture together. After successfully
  retrieving the furniture, Robot_3 will proceed to the packing area and then to the dock area.
  Meanwhile, after successfully retrieving the furniture, Robot_1 is instructed to proceed to the
  outdoor area and then to the pet area. After Robot_1 has collected the required items, it should
  head to the packing area and subsequently to the dock area. Robot_2 is responsible for visiting
  both the medicine area and the grocery area, it is important to note that Robot_2 must first
  locate the medicine area before moving on to the grocery area. After fetching the necessary
  items, Robot_2 is directed to make his way to the packing area and then proceed to the dock area.
map: supermarket
agents:
  r1: {start: dock}
  r2: {start: dock}
  r3: {start: dock}
root: t1
nodes:
  # Table II: "Task_1.1 and Task_1.4 can be executed at any time, while Task_1.2 and Task_1.3 must
  # be executed after Task_1.1 is completed."
  t1: "F(t1_1 & F t1_2) & F(t1_1 & F t1_3) & F t1_4"
  # Table II: "Task_1.1.1 will keep on until Task_1.1.2 happens, after which Task_1.1.3 will
  # eventually happen." An event cannot "keep on", so the waiting of the instruction ("Robot_1 ...
  # will remain until Robot_3 arrives") lives in leaf t1_1_1; here: 1.1.1 and 1.1.2, then 1.1.3.
  t1_1: "F t1_1_1 & F(t1_1_2 & F t1_1_3)"
  t1_1_1: "F(furniture_r1 & (furniture_r1 U furniture_r3))"   # r1 goes to furniture, waits for r3
  t1_1_2: "F furniture_r3"                                     # r3 arrives at furniture
  t1_1_3: "F(furniture_r1 & furniture_r3)"                     # retrieve furniture together
  # Table II: "Task_1.2.1 can be executed independently, after which Task_1.2.2 can be executed."
  t1_2: "F(t1_2_1 & F t1_2_2)"
  t1_2_1: "F packing_r3"
  t1_2_2: "F(!dock_r3 & F dock_r3)"
  # Table II: "Task_1.3.1 must be completed first, followed by Task_1.3.2, then Task_1.3.3, and
  # finally Task_1.3.4."
  t1_3: "F(t1_3_1 & F(t1_3_2 & F(t1_3_3 & F t1_3_4)))"
  t1_3_1: "F outdoor_r1"
  t1_3_2: "F pet_r1"
  t1_3_3: "F packing_r1"
  t1_3_4: "F(!dock_r1 & F dock_r1)"
  # Table II: "Task_1.4.1 is always executed first, followed by Task_1.4.2, then Task_1.4.3, and
  # finally Task_1.4.4." The medicine area is the health section of the map.
  t1_4: "F(t1_4_1 & F(t1_4_2 & F(t1_4_3 & F t1_4_4)))"
  t1_4_1: "F health_r2"
  t1_4_2: "F grocery_r2"
  t1_4_3: "F packing_r2"
  t1_4_4: "F(!dock_r2 & F dock_r2)"
