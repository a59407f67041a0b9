# Order-picking task 1 of the seed paper (Appendix C.A). Tree and levels as in GPT-4's HTN (Fig. 9);
# each node's formula follows the task-wise description of Table II, read as a person reads it
# under the activation semantics (docs/semantics.md): a child starts when its parent needs it,
# and what happens for it before does not count and does not harm. Idioms:
#   "A, then B" / "B after A"  F(A & F B)      B starts only once A is done
#   "in any order"             F A & F B       both start at once
#   "A after all of B1, B2"    F(B1 & F A) & F(B2 & F A)   A starts once B1 and B2 are done
#   "go back to the dock"      F dock_rX       sequenced after packing: it starts away from the
#                                              dock (robots start in the dock), so no F(!dock & ..)
#   "X waits in R until Y arrives"  F(R_X & !R_Y & (R_X U (R_X & R_Y)))   X is there first
#                                              and stays until both are there
# Composite propositions (child ids) are true at one letter only, the one at which the child is
# done; no parent needs two of them at the same letter.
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
  # be executed after Task_1.1 is completed." Instruction: "After successfully retrieving the
  # furniture, Robot_3 will proceed ..." / "Meanwhile, after successfully retrieving the
  # furniture, Robot_1 ..." -- 1.2 and 1.3 start once 1.1 is done; 1.4 (Robot_2) at once.
  t1: "F(t1_1 & F t1_2) & F(t1_1 & F t1_3) & F t1_4"
  # Table II: "Task_1.1.1 will keep on until Task_1.1.2 happens, after which Task_1.1.3 will
  # eventually happen." 1.1.1 (Robot_1 at furniture, waiting) and 1.1.2 (Robot_3 arrives) start
  # at once; the joint retrieval 1.1.3 starts after Robot_3's arrival. An event cannot "keep
  # on", so the waiting lives in leaf t1_1_1.
  t1_1: "F t1_1_1 & F(t1_1_2 & F t1_1_3)"
  # Instruction: "Robot_1 is assigned to the furniture area, where they will remain until
  # Robot_3 arrives": Robot_1 is in furniture first, without Robot_3, and stays there until
  # both are there.
  t1_1_1: "F(furniture_r1 & !furniture_r3 & (furniture_r1 U (furniture_r1 & furniture_r3)))"
  t1_1_2: "F furniture_r3"                        # "Robot_3 arrives at the furniture area"
  t1_1_3: "F(furniture_r1 & furniture_r3)"        # "retrieve furniture together"
  # Table II: "Task_1.2.1 can be executed independently, after which Task_1.2.2 can be executed."
  # Instruction: "Robot_3 will proceed to the packing area and then to the dock area."
  t1_2: "F(t1_2_1 & F t1_2_2)"
  t1_2_1: "F packing_r3"
  t1_2_2: "F dock_r3"                             # starts after packing: a plain F dock
  # Table II: "Task_1.3.1 must be completed first, followed by Task_1.3.2, then Task_1.3.3, and
  # finally Task_1.3.4." Instruction: "Robot_1 is instructed to proceed to the outdoor area and
  # then to the pet area. After Robot_1 has collected the required items, it should head to the
  # packing area and subsequently to the dock area." The chain starts after the furniture (t1).
  t1_3: "F(t1_3_1 & F(t1_3_2 & F(t1_3_3 & F t1_3_4)))"
  t1_3_1: "F outdoor_r1"
  t1_3_2: "F pet_r1"
  t1_3_3: "F packing_r1"
  t1_3_4: "F dock_r1"
  # Table II: "Task_1.4.1 is always executed first, followed by Task_1.4.2, then Task_1.4.3, and
  # finally Task_1.4.4." Instruction: "Robot_2 must first locate the medicine area before moving
  # on to the grocery area. After fetching the necessary items, Robot_2 is directed to make his
  # way to the packing area and then proceed to the dock area." The medicine area is the health
  # section of the map.
  t1_4: "F(t1_4_1 & F(t1_4_2 & F(t1_4_3 & F t1_4_4)))"
  t1_4_1: "F health_r2"
  t1_4_2: "F grocery_r2"
  t1_4_3: "F packing_r2"
  t1_4_4: "F dock_r2"
