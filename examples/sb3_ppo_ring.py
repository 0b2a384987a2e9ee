"""Stable-Baselines3 PPO on ``tmarl/Ring-v0``, with an evaluation env beside the training env.

    .venv/bin/pip install -e '.[sb3]'
    .venv/bin/python examples/sb3_ppo_ring.py --timesteps 20000

Two ring envs live in this process: the training env runs on libsumo here, SB3's evaluation env
(``EvalCallback``) transparently in a worker process (``sumo_nets.hosting``). No tmarl code is
needed beyond ``import sumo_nets``, which registers the Gymnasium ids.
"""

from __future__ import annotations

import argparse
import tempfile

import gymnasium as gym
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import EvalCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.logger import Logger
from stable_baselines3.common.monitor import Monitor

import sumo_nets  # noqa: F401  (registers tmarl/Ring-v0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timesteps", type=int, default=20_000)
    parser.add_argument("--n-steps", type=int, default=1024)
    parser.add_argument("--eval-every", type=int, default=5_000)
    parser.add_argument("--horizon-s", type=float, default=100.0, help="seconds of control per episode")
    args = parser.parse_args()

    ring = {"warmup_s": 75.0, "horizon_s": args.horizon_s}
    train = make_vec_env("tmarl/Ring-v0", n_envs=2, env_kwargs=ring, seed=0)  # a DummyVecEnv: 2 rings here
    evaluation = Monitor(gym.make("tmarl/Ring-v0", **ring))
    with tempfile.TemporaryDirectory() as folder:
        callback = EvalCallback(evaluation, eval_freq=args.eval_every, n_eval_episodes=1, log_path=folder, verbose=0)
        model = PPO("MlpPolicy", train, n_steps=args.n_steps, batch_size=min(256, args.n_steps), seed=0, verbose=0)
        model.set_logger(Logger(folder=None, output_formats=[]))  # SB3's default logger leaves a /tmp/SB3-* folder
        model.learn(total_timesteps=args.timesteps, callback=callback)
    print(f"trained {model.num_timesteps} steps; last evaluation return {callback.last_mean_reward:.1f}")
    train.close()
    evaluation.close()


if __name__ == "__main__":
    main()
