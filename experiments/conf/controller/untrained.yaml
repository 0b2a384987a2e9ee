# A learner's initial network, the baseline a trained row must beat (experiments/tasks/untrained.py).
# Report several initialisations (controller.init_seed=0,1,2), not one.
defaults:
  - untrained_schema
  - _self_

algo: ppo        # the learner, with its tuned config for this env
init_seed: 0     # the initialisation
