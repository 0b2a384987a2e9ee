# PI with saturation (Stern et al. 2018), Flow's and the literature's parameters (see controllers/pi_saturation.py).
defaults:
  - pi_saturation_schema
  - _self_

history_s: 38.0
gamma: 2.0
s_lower: 7.0
s_upper: 30.0
v_catch: 1.0
safe_gap_min: 4.0
