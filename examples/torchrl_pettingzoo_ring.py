"""TorchRL's own ``PettingZooWrapper`` over the multi-AV ring, and a random rollout through it.

    .venv/bin/python examples/torchrl_pettingzoo_ring.py --steps 200

The ParallelEnv is plain PettingZoo (``sumo_nets.ring_multi.parallel_env``), so TorchRL's wrapper
takes it unchanged: the AVs are one group, ``av``, with an agent dimension.
"""

from __future__ import annotations

import argparse
import warnings

from torchrl.envs import PettingZooWrapper
from torchrl.envs.utils import check_env_specs

from sumo_nets import ring_multi


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--num-avs", type=int, default=3)
    args = parser.parse_args()
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="PettingZoo in TorchRL is tested", category=UserWarning)
        env = PettingZooWrapper(
            ring_multi.parallel_env(num_avs=args.num_avs, warmup_s=10.0), categorical_actions=True, use_mask=False
        )
    check_env_specs(env, seed=0)
    rollout = env.rollout(args.steps)
    rewards = rollout["next", "av", "reward"]
    print(f"group {list(env.group_map)}: {rollout.batch_size[0]} steps, reward shape {tuple(rewards.shape)}")
    print(f"mean team reward {rewards.mean().item():.3f}")
    env.close()


if __name__ == "__main__":
    main()
