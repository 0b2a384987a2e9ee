# Seed 000's grid world for the rendezvous: positions only, one cell per move (9 moves), goal at
# the origin, for algo=q_table. cells=[42,48] is the seed's fine grid (5 cm). A trained table is
# scored on both robots, synchronised. Every key: robots/rendezvous/grid_world.py.
defaults:
  - rendezvous_grid_schema
  - _self_

name: rendezvous_grid
cells: [7, 8]
