# Example 1 of the seed paper (dishwasher loading), tree as in GPT-4's HTN (Fig. 6). No map: the
# propositions are declared below. Task_1 follows the paper's equation (2), F(T1.1 & F T1.2),
# which the paper itself prefers over the literal reading of Table I's sentence.
name: dishwasher
instruction: >-
  Place items into the dishwasher. You should put plates, mugs and utensils into the lower rack in
  any order. After putting items to the lower rack, then put things into upper rack, first put
  saucers, and then put cups.
propositions:
  plates_lower: {description: "plates are put into the lower rack"}
  mugs_lower: {description: "mugs are put into the lower rack"}
  utensils_lower: {description: "utensils are put into the lower rack"}
  saucers_upper: {description: "saucers are put into the upper rack"}
  cups_upper: {description: "cups are put into the upper rack"}
root: t1
nodes:
  t1: "F(t1_1 & F t1_2)"                    # Table I: Task_1.1 precedes Task_1.2
  t1_1: "F t1_1_1 & F t1_1_2 & F t1_1_3"    # Table I: eventually each, any order
  t1_1_1: "F plates_lower"
  t1_1_2: "F mugs_lower"
  t1_1_3: "F utensils_lower"
  t1_2: "F(t1_2_1 & F t1_2_2)"              # Table I: Task_1.2.1 precedes Task_1.2.2
  t1_2_1: "F saucers_upper"
  t1_2_2: "F cups_upper"
