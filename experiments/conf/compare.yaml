# The main job: the ring under IDM only and under FollowerStopper, side by side.
# Add a controller: +controller@controllers.pi_saturation=pi_saturation
defaults:
  - compare_schema
  - env: ring
  - controller@controllers.idm: idm
  - controller@controllers.follower_stopper: follower_stopper
  - _self_

seed: 0

hydra:
  job:
    name: compare
  run:
    dir: outputs/compare/${env.name}-seed${seed}-${now:%Y%m%d-%H%M%S}
