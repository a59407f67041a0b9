# The order-picking supermarket of the H-LTL planning papers (see docs/maps.md).
# Format: hltl_env/world/mapfile.py. 40 x 15 grid, 4-connected, 600 - 60 = 540 free cells.
name: supermarket
description: >-
  Order-picking supermarket: a 40x15 grid with six 2x5 shelves; each section is the two aisle
  columns beside its shelf (y = 8..12); robots start in the dock and deliver to packing.
grid:
  width: 40
  height: 15
  obstacles:          # shelves [x0, x1, y0, y1], inclusive
    - [6, 7, 8, 12]
    - [11, 12, 8, 12]
    - [16, 17, 8, 12]
    - [21, 22, 8, 12]
    - [26, 27, 8, 12]
    - [31, 32, 8, 12]
capacity: 1           # one robot per cell (the published planner's paths are collision-free)
regions:
  grocery:
    cells: [[5, 5, 8, 12], [8, 8, 8, 12]]
    synonyms: [groceries, produce, fresh food]
  health:
    cells: [[10, 10, 8, 12], [13, 13, 8, 12]]
    synonyms: [medicine, pharmaceuticals, pharmacy, medical, drugstore, health and beauty]
  outdoor:
    cells: [[15, 15, 8, 12], [18, 18, 8, 12]]
    synonyms: [outdoor goods, outdoor products, garden, garden centre, garden center, patio]
  pet:
    cells: [[20, 20, 8, 12], [23, 23, 8, 12]]
    synonyms: [pet supplies, pet food, pet shop]
  furniture:
    cells: [[25, 25, 8, 12], [28, 28, 8, 12]]
    synonyms: [home furnishings, furnishings]
  electronics:
    cells: [[30, 30, 8, 12], [33, 33, 8, 12]]
    synonyms: [electronic items, tech, appliances]
  dock:
    cells: [[2, 5, 0, 5]]
    synonyms: [docking area, docking zone, depot, loading bay, loading dock, loading area]
  packing:
    cells: [[35, 38, 0, 3]]
    synonyms: [packing zone, packing area, packing station, checkout, checkouts]
