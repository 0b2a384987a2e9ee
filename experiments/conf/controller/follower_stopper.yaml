# FollowerStopper (Stern et al. 2018), seed table 4.2.
defaults:
  - follower_stopper_schema
  - _self_

desired_speed: 4.15
dx0: [4.5, 5.25, 6.0]
decel: [1.5, 1.0, 0.5]
