# Region-level twin of supermarket.yaml (format: hltl_env/world/mapfile.py): 28 declared nodes
# (85 with corridor nodes) instead of 540 cells. Each declared node stands for grid cells, and the
# distance between any two declared nodes equals the grid distance between their cells, so the
# distance between every pair of regions equals the grid's (tests/world/test_maps.py checks both).
#
#   j<x>            front-aisle junction, cell (x, 7), under each aisle column (unlabelled)
#   <section>.w/.e  the section's west / east aisle column, cells (x, 8..12); joined to j<x> by 1
#   dock.n, dock.s  dock cells (5, 5) (towards the aisles) and (5, 3) (towards packing), joined
#                   through dock.m (5, 4), so that moving inside the dock never leaves it
#   packing         packing cell (35, 3)
#
# Sections and the dock are two nodes, not one, because one point cannot be right: on the grid
# grocery-health = health-outdoor = 2 but grocery-outdoor = 9 (going round a shelf costs 5), so a
# single health node would be a shortcut of length 4; likewise packing-dock 30 + dock-j5 2 would
# undercut packing-j5 = 34. Neighbouring sections are linked east aisle -> west aisle with length 2
# (through the gap column); the dock-packing front aisle has length 30. Every shortest path
# between two regions can avoid all other regions.
name: supermarket_regions
description: >-
  The supermarket at region level: dock, packing and the two aisles of each of the six sections,
  joined by a front-aisle backbone; region-to-region distances equal the grid map's.
nodes:
  dock.n: [5, 5]
  dock.m: [5, 4]
  dock.s: [5, 3]
  packing: [35, 3]
  grocery.w: [5, 10]
  grocery.e: [8, 10]
  health.w: [10, 10]
  health.e: [13, 10]
  outdoor.w: [15, 10]
  outdoor.e: [18, 10]
  pet.w: [20, 10]
  pet.e: [23, 10]
  furniture.w: [25, 10]
  furniture.e: [28, 10]
  electronics.w: [30, 10]
  electronics.e: [33, 10]
  # front-aisle junctions (unlabelled), y = 7
  j5: [5, 7]
  j8: [8, 7]
  j10: [10, 7]
  j13: [13, 7]
  j15: [15, 7]
  j18: [18, 7]
  j20: [20, 7]
  j23: [23, 7]
  j25: [25, 7]
  j28: [28, 7]
  j30: [30, 7]
  j33: [33, 7]
edges:
  # backbone
  - [j5, j8, {length: 3}]
  - [j8, j10, {length: 2}]
  - [j10, j13, {length: 3}]
  - [j13, j15, {length: 2}]
  - [j15, j18, {length: 3}]
  - [j18, j20, {length: 2}]
  - [j20, j23, {length: 3}]
  - [j23, j25, {length: 2}]
  - [j25, j28, {length: 3}]
  - [j28, j30, {length: 2}]
  - [j30, j33, {length: 3}]
  # aisles off the backbone
  - [grocery.w, j5]
  - [grocery.e, j8]
  - [health.w, j10]
  - [health.e, j13]
  - [outdoor.w, j15]
  - [outdoor.e, j18]
  - [pet.w, j20]
  - [pet.e, j23]
  - [furniture.w, j25]
  - [furniture.e, j28]
  - [electronics.w, j30]
  - [electronics.e, j33]
  # neighbouring sections, through the gap column
  - [grocery.e, health.w, {length: 2}]
  - [health.e, outdoor.w, {length: 2}]
  - [outdoor.e, pet.w, {length: 2}]
  - [pet.e, furniture.w, {length: 2}]
  - [furniture.e, electronics.w, {length: 2}]
  # dock and packing
  - [dock.n, dock.m]
  - [dock.m, dock.s]
  - [dock.n, j5, {length: 2}]
  - [packing, j33, {length: 6}]
  - [dock.s, packing, {length: 30}]
regions:
  grocery:
    nodes: [grocery.w, grocery.e]
    synonyms: [groceries, produce, fresh food]
  health:
    nodes: [health.w, health.e]
    synonyms: [medicine, pharmaceuticals, pharmacy, medical, drugstore, health and beauty]
  outdoor:
    nodes: [outdoor.w, outdoor.e]
    synonyms: [outdoor goods, outdoor products, garden, garden centre, garden center, patio]
  pet:
    nodes: [pet.w, pet.e]
    synonyms: [pet supplies, pet food, pet shop]
  furniture:
    nodes: [furniture.w, furniture.e]
    synonyms: [home furnishings, furnishings]
  electronics:
    nodes: [electronics.w, electronics.e]
    synonyms: [electronic items, tech, appliances]
  dock:
    nodes: [dock.n, dock.m, dock.s]
    synonyms: [docking area, docking zone, depot, loading bay, loading dock, loading area]
  packing:
    nodes: [packing]
    synonyms: [packing zone, packing area, packing station, checkout, checkouts]
