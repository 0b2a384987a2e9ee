# The tmarl ring benchmark (experiments.benchmark env=ring; experiments/studies/ring_benchmark.py).
# Every row at every length, on the evaluation seeds, under the safe fail-safe by default
# (study.failsafe=seed: the seed's, which lets an AV tailgate). Seeds are disjoint: training
# (train_seeds), selection (best.pt, the constant's accel, the oracle's U) and reporting (eval_seeds).
module: experiments.studies.ring_benchmark
lengths: [220, 230, 240, 250, 260, 270]
eval_seeds: [100, 101, 102, 103, 104]
selection_seeds: [1000, 1001]
train_seeds: [0, 1, 2]
failsafe: time_headway
constant_accels: [0.0, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0]
constant_offsets: [0.0, 0.1, 0.25, 0.4, 0.5, 0.6, 0.75, 1.0, 1.5, 2.0, 3.0]  # m/s, constant rows on env.action=speed_offset;
                                                          # those rows raise env.max_speed_offset to 3 for it
constant_gains: [0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0]  # m/s, constant rows on env.action=catch_up_gain (PI's v_catch: 1);
                                                          # those rows raise env.max_catch_up_gain to 4 for it
oracle_fractions: [0.85, 0.9, 0.95, 1.0]
headway_length: 260
report_only: false  # true: DIR's report again from DIR/results.json (hydra.run.dir=DIR), running nothing
protocol:
  override_s: 300.0
  control_s: 300.0
  window_s: 100.0
rows:
  # A network's row (untrained, learner) prints its action set as composed, a learner's its budget
  # (frames, the decision period) too; note: what else differs from the seed.
  # one AV (env=ring)
  idm:
    label: IDM only
    name: idm
  follower_stopper:
    label: FollowerStopper (U 4.15 m/s)
    name: follower_stopper
  follower_stopper_oracle:
    label: FollowerStopper, U tuned per length (oracle)
    kind: follower_stopper_oracle
  pi_saturation:
    label: PI with saturation
    name: pi_saturation
  constant:
    label: best constant acceleration
    kind: constant
  constant_gain:
    label: best constant catch-up gain (10 s mean speed + g x PI's catch-up share)
    kind: constant
    env_overrides: ["env.action=catch_up_gain", "env.observe_speed_average_s=10", "env.max_catch_up_gain=4"]   # PI's target, its v_catch the action
  constant_offset:
    label: best constant speed offset (10 s mean speed + c)
    kind: constant
    env_overrides: ["env.action=speed_offset", "env.observe_speed_average_s=10", "env.max_speed_offset=3"]   # the offset PPO row's action
  random:
    label: random acceleration, uniform in [-1, 1] m/s^2
    name: random_accel
  untrained_ppo:
    label: PPO, untrained
    kind: untrained
    name: ppo
    overrides: ["env.observe_density=true", "env.action_repeat=5", "algo.init_policy_scale=0.01"]   # the PPO row's network
  ppo:
    label: PPO
    kind: learner
    name: ppo
    frames: 120000  # decisions, one every 0.5 s (600k SUMO steps)
    overrides: &per_step_ppo ["env.length_range=[220,270]", "env.warmup_s=75", "env.observe_density=true", "env.action_repeat=5",
                "algo.gamma=0.995", "algo.frames_per_batch=3000", "algo.minibatch_size=500", "algo.init_log_std=-2.0",
                "algo.anneal_lr=true", "algo.init_policy_scale=0.01", "eval_every=60000",
                "collector.workers=1", "collector.envs_per_worker=8"]
    note: "seed: 1M steps of 0.1 s; MLP (64, 64), lr 1e-4 annealed to 0, sigma 0.135 (seed: (512, 512, 512), 1e-6), the mean gap observed, 8 rings per worker"
  untrained_ppo_offset:
    label: PPO on speed offsets, untrained
    kind: untrained
    name: ppo
    overrides: ["env.action=speed_offset", "env.observe_speed_average_s=10", "env.observe_density=true",
                "env.action_repeat=50", "algo.init_policy_scale=0.01", "algo.init_action=0.5"]   # the offset PPO row's network
    note: "output layer scaled by 0.01, its bias set to the offset +0.5"
  ppo_offset:
    label: PPO on speed offsets
    kind: learner
    name: ppo
    # decisions, one every 5 s (3.6M controlled SUMO steps, as many again warming up). With a decision
    # every 0.5 s (action_repeat 5, gamma 0.995, 480k decisions) the curves wandered around the constant
    # (docs/results/ring.md); the catch-up rule loses nothing held for 5 s, and each decision's effect
    # on the return is ten times larger. 72k decisions with the lr annealed: at 48k and a constant lr
    # the curves peaked at 28.8k-38.4k and ended below their peaks. Sigma 0.22: at 0.37 the policy kept
    # an offset of +0.2 m/s at small gaps, where the catch-up rule has 0
    frames: 72000
    train_seeds: [0, 1, 2, 3, 4]  # the headline row: 5 training seeds (seed 3 stays at its start)
    overrides: ["env.length_range=[220,270]", "env.warmup_s=300", "env.action=speed_offset",
                "env.observe_speed_average_s=10", "env.observe_density=true", "env.action_repeat=50",
                "algo.gamma=0.95", "algo.frames_per_batch=480", "algo.minibatch_size=120", "algo.init_log_std=-1.5",
                "algo.lr=3e-4", "algo.anneal_lr=true", "algo.init_policy_scale=0.01", "algo.init_action=0.5",
                "eval_every=9600", "collector.workers=1", "collector.envs_per_worker=8"]
    note: "trained after 300 s of IDM (seed: 1M steps of 0.1 s, 75 s); MLP (64, 64), lr 3e-4 annealed to 0, sigma 0.22, gamma 0.95, started at the offset +0.5, the mean gap observed, 8 rings per worker"
  # A residual on the catch-up rule: the offset is added to "10 s mean speed + 0.75 m/s x PI's
  # catch-up share" (env.offset_catch_up_gain), so that an offset of 0 drives as the constant
  # catch-up gain 0.75, the one-AV row to beat. Its trivial rows: a constant offset on the rule
  # (0 among them) and the untrained network, which commands about 0
  constant_catch_up_offset:
    label: best constant speed offset on the catch-up rule (10 s mean speed + 0.75 m/s x PI's catch-up share + c)
    kind: constant
    env_overrides: ["env.action=speed_offset", "env.observe_speed_average_s=10", "env.offset_catch_up_gain=0.75"]
    constants: [-0.5, -0.25, -0.1, 0.0, 0.1, 0.25, 0.5]  # m/s; 0 is the constant catch-up gain 0.75
  untrained_ppo_catch_up:
    label: PPO on speed offsets on the catch-up rule, untrained
    kind: untrained
    name: ppo
    overrides: ["env.action=speed_offset", "env.observe_speed_average_s=10", "env.offset_catch_up_gain=0.75",
                "env.observe_density=true", "env.action_repeat=50", "algo.init_policy_scale=0.01",
                "algo.init_action=0.0"]   # the residual PPO row's network
    note: "output layer scaled by 0.01, its bias set to the offset 0 (the catch-up rule itself)"
  ppo_catch_up:
    label: PPO on speed offsets on the catch-up rule (a residual)
    kind: learner
    name: ppo
    # decisions, one every 5 s: the ppo_offset row's recipe, started at the rule, with gamma 0.99 (at 0.95
    # the curves left the rule downhill), 16 episodes per update instead of 8 and sigma annealed from 0.22
    # to 0.03: with 8 episodes and sigma learned, every seed learned the rule + 0.05-0.10 m/s, below the
    # rule (docs/results/ring.md, "PPO as a residual on the catch-up rule")
    frames: 72000
    overrides: ["env.length_range=[220,270]", "env.warmup_s=300", "env.action=speed_offset",
                "env.observe_speed_average_s=10", "env.offset_catch_up_gain=0.75", "env.observe_density=true",
                "env.action_repeat=50", "algo.gamma=0.99", "algo.frames_per_batch=960", "algo.minibatch_size=240",
                "algo.init_log_std=-1.5", "algo.final_log_std=-3.5", "algo.lr=3e-4", "algo.anneal_lr=true",
                "algo.init_policy_scale=0.01", "algo.init_action=0.0", "eval_every=9600", "collector.workers=1",
                "collector.envs_per_worker=8"]
    note: "trained after 300 s of IDM (seed: 1M steps of 0.1 s, 75 s); MLP (64, 64), lr 3e-4 annealed to 0, sigma 0.22 annealed to 0.03, gamma 0.99, 16 episodes per update, started at the offset 0 (the catch-up rule), the mean gap observed, 8 rings per worker"
  # three AVs (env=ring_multi): the same controllers drive every AV
  idm_3:
    label: 3 AVs, IDM only
    name: idm
    env: ring_multi
  follower_stopper_3:
    label: 3 AVs, FollowerStopper (U 4.15 m/s)
    name: follower_stopper
    env: ring_multi
  pi_saturation_3:
    label: 3 AVs, PI with saturation
    name: pi_saturation
    env: ring_multi
  constant_3:
    label: 3 AVs, best constant acceleration
    kind: constant
    env: ring_multi
  constant_gain_3:
    label: 3 AVs, best constant catch-up gain (10 s mean speed + g x PI's catch-up share)
    kind: constant
    env: ring_multi
    env_overrides: ["env.action=catch_up_gain", "env.observe_speed_average_s=10", "env.max_catch_up_gain=4"]
  random_3:
    label: 3 AVs, random acceleration, uniform in [-1, 1] m/s^2
    name: random_accel
    env: ring_multi
  untrained_shared_ppo_3:
    label: 3 AVs, shared PPO, untrained
    kind: untrained
    name: shared_ppo
    env: ring_multi
    overrides: ["env.observe_density=true", "env.action_repeat=5", "algo.init_policy_scale=0.01"]   # the shared PPO row's network
  constant_offset_3:
    label: 3 AVs, best constant speed offset
    kind: constant
    env: ring_multi
    env_overrides: ["env.action=speed_offset", "env.observe_speed_average_s=10", "env.max_speed_offset=3"]   # VDN's and QMIX's action, continuous
  constant_catch_up_offset_3:
    label: 3 AVs, best constant speed offset on a catch-up rule (10 s mean speed + 2 m/s x PI's catch-up share + c)
    kind: constant
    env: ring_multi
    # the rule's gain 2 from examples/ring_headroom.py offset --avs 3 on the selection seeds (0.25:2 the best
    # of the rules tried); the env applies the catch-up term every SUMO step
    env_overrides: ["env.action=speed_offset", "env.observe_speed_average_s=10", "env.offset_catch_up_gain=2"]
    constants: [0.0, 0.1, 0.25, 0.4, 0.5, 0.75]  # m/s
  untrained_vdn_3:
    label: 3 AVs, VDN, untrained
    kind: untrained
    name: vdn
    env: ring_multi
    overrides: ["env.action=discrete_speed_offset", "env.discrete_levels=5", "env.observe_speed_average_s=10",
                "env.action_repeat=5", "env.observe_density=true"]   # the VDN row's network
  untrained_shared_ppo_offset_3:
    label: 3 AVs, shared PPO on speed offsets, untrained
    kind: untrained
    name: shared_ppo
    env: ring_multi
    overrides: &untrained_ppo_offset_3 ["env.action=speed_offset", "env.observe_speed_average_s=10", "env.observe_density=true",
                "env.max_speed_offset=2", "env.action_repeat=50", "algo.init_policy_scale=0.01",
                "algo.init_action=1.0"]   # the offset shared PPO row's network
    note: "output layer scaled by 0.01, its bias set to the offset +1 (the 3-AV best constant)"
  shared_ppo_offset_3:
    label: 3 AVs, shared PPO on speed offsets
    kind: learner
    name: shared_ppo
    env: ring_multi
    # team decisions, one every 5 s, as ppo_offset decides (86k agent decisions). With sigma 0.37 and
    # each agent's own critic, the curves fell below the constant (docs/results/ring.md)
    frames: 28800
    overrides: ["env.length_range=[220,270]", "env.warmup_s=300", "env.action=speed_offset",
                "env.observe_speed_average_s=10", "env.observe_density=true", "env.max_speed_offset=2",
                "env.action_repeat=50", "algo.gamma=0.95", "algo.frames_per_batch=480", "algo.minibatch_size=120",
                "algo.init_log_std=-2.0", "algo.lr=3e-4", "algo.init_policy_scale=0.01", "algo.init_action=1.0",
                "algo.centralised_critic=true", "algo.critic_state=true", "algo.anneal_lr=true",
                "eval_every=4800", "collector.workers=1", "collector.envs_per_worker=8"]
    note: "trained after 300 s of IDM (seed: 1M steps of 0.1 s, 75 s); MLP (64, 64), lr 3e-4 annealed to 0, sigma 0.135, gamma 0.95, a critic on every agent's observation and the ring's state, started at the offset +1 (the 3-AV best constant), the mean gap observed, 8 rings per worker"
  untrained_independent_ppo_offset_3:
    label: 3 AVs, independent PPO on speed offsets, untrained
    kind: untrained
    name: independent_ppo
    env: ring_multi
    overrides: *untrained_ppo_offset_3  # the same as untrained_shared_ppo_offset_3
    note: "output layers scaled by 0.01, their bias set to the offset +1 (the 3-AV best constant)"
  independent_ppo_offset_3:
    label: 3 AVs, independent PPO on speed offsets
    kind: learner
    name: independent_ppo
    env: ring_multi
    frames: 28800  # team decisions, one every 5 s
    overrides: ["env.length_range=[220,270]", "env.warmup_s=300", "env.action=speed_offset",
                "env.observe_speed_average_s=10", "env.observe_density=true", "env.max_speed_offset=2",
                "env.action_repeat=50", "algo.gamma=0.95", "algo.frames_per_batch=480", "algo.minibatch_size=120",
                "algo.init_log_std=-2.0", "algo.lr=3e-4", "algo.init_policy_scale=0.01", "algo.init_action=1.0",
                "algo.critic_state=true", "algo.anneal_lr=true",
                "eval_every=4800", "collector.workers=1", "collector.envs_per_worker=8"]
    note: "trained after 300 s of IDM (seed: 1M steps of 0.1 s, 75 s); one actor and one critic per AV, each critic on its AV's observation and the ring's state; MLP (64, 64), lr 3e-4 annealed to 0, sigma 0.135, gamma 0.95, started at the offset +1 (the 3-AV best constant), the mean gap observed, 8 rings per worker"
  # Residuals on the 3-AV catch-up rule: each AV's offset is added to "10 s mean speed + 2 m/s x PI's
  # catch-up share" (env.offset_catch_up_gain=2), started at +0.25, the constant_catch_up_offset_3 row's
  # choice, so that the untrained networks drive as the row to beat
  untrained_shared_ppo_catch_up_3:
    label: 3 AVs, shared PPO on speed offsets on the catch-up rule, untrained
    kind: untrained
    name: shared_ppo
    env: ring_multi
    overrides: &untrained_ppo_catch_up_3 ["env.action=speed_offset", "env.observe_speed_average_s=10", "env.offset_catch_up_gain=2",
                "env.observe_density=true", "env.action_repeat=50", "algo.init_policy_scale=0.01",
                "algo.init_action=0.25"]   # the residual shared PPO row's network
    note: "output layer scaled by 0.01, its bias set to the offset +0.25 (the 3-AV catch-up rule's best constant)"
  shared_ppo_catch_up_3:
    label: 3 AVs, shared PPO on speed offsets on the catch-up rule (a residual)
    kind: learner
    name: shared_ppo
    env: ring_multi
    # team decisions, one every 5 s; the 1-AV residual's gamma, batch and sigma schedule
    frames: 43200
    overrides: ["env.length_range=[220,270]", "env.warmup_s=300", "env.action=speed_offset",
                "env.observe_speed_average_s=10", "env.offset_catch_up_gain=2", "env.observe_density=true",
                "env.action_repeat=50", "algo.gamma=0.99", "algo.frames_per_batch=960", "algo.minibatch_size=240",
                "algo.init_log_std=-2.0", "algo.final_log_std=-3.5", "algo.lr=3e-4", "algo.anneal_lr=true",
                "algo.init_policy_scale=0.01", "algo.init_action=0.25", "algo.centralised_critic=true",
                "algo.critic_state=true", "eval_every=7200", "collector.workers=1", "collector.envs_per_worker=8"]
    note: "trained after 300 s of IDM (seed: 1M steps of 0.1 s, 75 s); MLP (64, 64), lr 3e-4 annealed to 0, sigma 0.135 annealed to 0.03, gamma 0.99, 16 episodes per update, a critic on every agent's observation and the ring's state, started at the offset +0.25 on the catch-up rule, the mean gap observed, 8 rings per worker"
  untrained_independent_ppo_catch_up_3:
    label: 3 AVs, independent PPO on speed offsets on the catch-up rule, untrained
    kind: untrained
    name: independent_ppo
    env: ring_multi
    overrides: *untrained_ppo_catch_up_3  # the same as untrained_shared_ppo_catch_up_3
    note: "output layers scaled by 0.01, their bias set to the offset +0.25 (the 3-AV catch-up rule's best constant)"
  independent_ppo_catch_up_3:
    label: 3 AVs, independent PPO on speed offsets on the catch-up rule (a residual)
    kind: learner
    name: independent_ppo
    env: ring_multi
    frames: 43200  # team decisions, one every 5 s
    overrides: ["env.length_range=[220,270]", "env.warmup_s=300", "env.action=speed_offset",
                "env.observe_speed_average_s=10", "env.offset_catch_up_gain=2", "env.observe_density=true",
                "env.action_repeat=50", "algo.gamma=0.99", "algo.frames_per_batch=960", "algo.minibatch_size=240",
                "algo.init_log_std=-2.0", "algo.final_log_std=-3.5", "algo.lr=3e-4", "algo.anneal_lr=true",
                "algo.init_policy_scale=0.01", "algo.init_action=0.25", "algo.critic_state=true",
                "eval_every=7200", "collector.workers=1", "collector.envs_per_worker=8"]
    note: "trained after 300 s of IDM (seed: 1M steps of 0.1 s, 75 s); one actor and one critic per AV, each critic on its AV's observation and the ring's state; MLP (64, 64), lr 3e-4 annealed to 0, sigma 0.135 annealed to 0.03, gamma 0.99, 16 episodes per update, started at the offset +0.25 on the catch-up rule, the mean gap observed, 8 rings per worker"
  # VDN and QMIX on the same rule: 5 offsets, -0.25 to +0.75 m/s in steps of 0.25 (+0.25, the row to
  # beat, among them; none brakes the ring)
  untrained_vdn_catch_up_3:
    label: 3 AVs, VDN on 5 speed offsets on the catch-up rule, untrained
    kind: untrained
    name: vdn
    env: ring_multi
    overrides: ["env.action=discrete_speed_offset", "env.discrete_levels=5", "env.min_speed_offset=-0.25",
                "env.max_speed_offset=0.75", "env.observe_speed_average_s=10", "env.offset_catch_up_gain=2",
                "env.observe_density=true", "env.action_repeat=50"]   # the residual VDN and QMIX rows' agent network
  vdn_catch_up_3:
    label: 3 AVs, VDN on 5 speed offsets on the catch-up rule
    kind: learner
    name: vdn
    env: ring_multi
    frames: 28800  # team decisions, one every 5 s
    overrides: ["env.length_range=[220,270]", "env.warmup_s=300", "env.action=discrete_speed_offset",
                "env.discrete_levels=5", "env.min_speed_offset=-0.25", "env.max_speed_offset=0.75",
                "env.observe_speed_average_s=10", "env.offset_catch_up_gain=2", "env.observe_density=true",
                "env.action_repeat=50", "algo.gamma=0.95", "algo.value_estimator=td_lambda", "algo.reward_center=true",
                "algo.eps_frames=9600", "eval_every=4800", "collector.workers=1", "collector.envs_per_worker=8"]
    note: "trained after 300 s of IDM (seed: 1M steps of 0.1 s, 75 s, 2 accelerations); GRU 64, TD(lambda), reward centering, gamma 0.95, epsilon annealed over 9.6k decisions, the mean gap observed, 8 rings per worker"
  qmix_catch_up_3:
    label: 3 AVs, QMIX on 5 speed offsets on the catch-up rule
    kind: learner
    name: qmix
    env: ring_multi
    frames: 28800  # team decisions, one every 5 s
    # vdn_catch_up_3's list and a Polyak target: with the hard copy every 200 gradient steps, 5
    # training seeds returned 11,251 +- 89 on the evaluation seeds (docs/results/ring.md)
    overrides: ["env.length_range=[220,270]", "env.warmup_s=300", "env.action=discrete_speed_offset",
                "env.discrete_levels=5", "env.min_speed_offset=-0.25", "env.max_speed_offset=0.75",
                "env.observe_speed_average_s=10", "env.offset_catch_up_gain=2", "env.observe_density=true",
                "env.action_repeat=50", "algo.gamma=0.95", "algo.value_estimator=td_lambda", "algo.reward_center=true",
                "algo.eps_frames=9600", "eval_every=4800", "collector.workers=1", "collector.envs_per_worker=8",
                "algo.target_tau=0.005"]
    note: "trained after 300 s of IDM (seed: 1M steps of 0.1 s, 75 s, 2 accelerations); GRU 64, TD(lambda), reward centering, gamma 0.95, epsilon annealed over 9.6k decisions, a Polyak target (tau 0.005), the mean gap observed, 8 rings per worker"
  shared_ppo_3:
    label: 3 AVs, shared PPO
    kind: learner
    name: shared_ppo
    env: ring_multi
    frames: 120000  # team decisions, one every 0.5 s (360k agent steps)
    overrides: *per_step_ppo  # the same as ppo
    note: "seed: 1M steps of 0.1 s; MLP (64, 64), lr 1e-4 annealed to 0, sigma 0.135, the mean gap observed, 8 rings per worker"
  independent_ppo_3:
    label: 3 AVs, independent PPO
    kind: learner
    name: independent_ppo
    env: ring_multi
    frames: 120000  # team decisions, one every 0.5 s (360k agent steps)
    overrides: *per_step_ppo  # the same as ppo
    note: "seed: 1M steps of 0.1 s; MLP (64, 64), lr 1e-4 annealed to 0, sigma 0.135, the mean gap observed, 8 rings per worker"
  vdn_3:
    label: 3 AVs, VDN
    kind: learner
    name: vdn
    env: ring_multi
    frames: 60000  # team decisions, one every 0.5 s
    overrides: &per_step_value_decomposition_3 ["env.length_range=[220,270]", "env.warmup_s=75", "env.observe_density=true",
                "env.action=discrete_speed_offset", "env.discrete_levels=5", "env.observe_speed_average_s=10",
                "env.action_repeat=5", "algo.value_estimator=td_lambda", "algo.eps_frames=20000",
                "algo.reward_center=true", "eval_every=10000"]
    note: "seed: 1M steps of 0.1 s, 2 accelerations; GRU 64, TD(lambda), reward centering"
  qmix_3:
    label: 3 AVs, QMIX
    kind: learner
    name: qmix
    env: ring_multi
    frames: 60000  # team decisions, one every 0.5 s
    overrides: *per_step_value_decomposition_3  # the same as vdn_3
    note: "seed: 1M steps of 0.1 s, 2 accelerations; GRU 64, TD(lambda), reward centering"
