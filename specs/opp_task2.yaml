# Order-picking task 2 of the seed paper (Appendix C.B). Tree and levels as in GPT-4's HTN
# (Fig. 11), formulas from Table III, read under the activation semantics; idioms as in
# opp_task1.yaml. "First ..., following this ..., lastly ..." is the strict reading: the leaves of
# a group start only once the previous group is done, so an early visit (grocery on the way to
# furniture) does not count, and does not harm.
name: opp_task2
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
  r1: {start: dock}
root: t1
nodes:
  # Table III: "Task_1.1 must be completed before Task_1.2 begins, and Task_1.2 must be completed
  # before Task_1.3 begins." Instruction: "After collecting all the necessary items, the robot
  # will proceed to the packing zone and subsequently move to the docking area."
  t1: "F(t1_1 & F(t1_2 & F t1_3))"
  # Table III: "Task_1.1.1 must be completed before Task_1.1.2 can begin, and Task_1.1.2 must be
  # completed before Task_1.1.3 can begin." Instruction: "The robot will prioritize collecting
  # furniture and outdoor goods first. Following this, it will focus on obtaining pharmaceutical
  # and grocery items. Lastly, it will gather electronics and pet supplies." Strict groups.
  t1_1: "F(t1_1_1 & F(t1_1_2 & F t1_1_3))"
  # Table III: "Either Task_1.1.1.1 or Task_1.1.1.2 can be executed first, and their completion is
  # independent of each other" -- any order, both required.
  t1_1_1: "F t1_1_1_1 & F t1_1_1_2"
  t1_1_1_1: "F furniture_r1"
  t1_1_1_2: "F outdoor_r1"
  # Table III: "Either Task_1.1.2.1 or Task_1.1.2.2 can be performed first, and completing one
  # does not restrict the initiation or completion of the other." -- any order, both required.
  t1_1_2: "F t1_1_2_1 & F t1_1_2_2"
  t1_1_2_1: "F health_r1"        # pharmaceuticals: the health section
  t1_1_2_2: "F grocery_r1"
  # Table III: "Task_1.1.3.1 and Task_1.1.3.2 can be executed independently, and both should
  # eventually be completed."
  t1_1_3: "F t1_1_3_1 & F t1_1_3_2"
  t1_1_3_1: "F electronics_r1"
  t1_1_3_2: "F pet_r1"
  t1_2: "F packing_r1"           # "the robot will proceed to the packing zone"
  t1_3: "F dock_r1"              # "and subsequently move to the docking area": starts after packing
