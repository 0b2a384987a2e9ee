# @package _global_
# The seed's DQN acts in {-1, +1} m/s^2.
env:
  action: discrete
