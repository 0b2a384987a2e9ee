# @package study
# The full profile: about an hour on this machine's 2 cores (README). Each learned row keeps its
# tuned config (conf/tuned/<env>_<algo>.yaml) and trains for these frames per seed.
profile: full
rows:
  ppo:
    frames: 360000
  shared_ppo:
    frames: 180000
  independent_ppo:
    frames: 180000
  vdn:
    frames: 120000
  qmix:
    frames: 120000
