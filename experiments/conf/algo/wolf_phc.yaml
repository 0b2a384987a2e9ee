# WoLF-PHC over fuzzy Q-iteration, as seed 000 combines them: each sweep backs theta up and then
# moves every core's mixed policy towards its greedy action by delta_w (winning) or delta_l
# (losing, > delta_w). Stops once theta has converged and the policy has settled.
# Every key: marl/config.py, WoLFPHCConfig.
defaults:
  - wolf_phc_schema
  - _self_

name: wolf_phc
gamma: 0.96
xi: 0.05
delta_w: 0.02
delta_l: 0.08
synchronise: true
