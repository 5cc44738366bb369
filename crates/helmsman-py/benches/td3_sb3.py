"""Stable-Baselines3's TD3 on ``helmsman/PathFollowing-v0``, as a user would run it, with
the arguments and the schedule of ``td3_common.py``: ``train_freq=1``,
``gradient_steps=1``, ``learning_starts`` steps of random actions, Gaussian action noise,
``net_arch`` the hidden widths of actor and critics. Part of
``cargo xtask bench trainers``.

    python td3_sb3.py --net 64-64 --seed 1 --steps 3000
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Sequence

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import td3_common as common  # noqa: E402


def main(argv: Sequence[str] | None = None) -> None:
    args = common.parse_args(argv, "Stable-Baselines3 TD3 on helmsman/PathFollowing-v0")
    torch = common.import_torch(threads=1)
    import stable_baselines3
    from stable_baselines3 import TD3
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.noise import NormalActionNoise

    print(common.versions(torch=torch.__version__,
                          stable_baselines3=stable_baselines3.__version__), flush=True)
    timer = common.Timer()
    start_at = args.learning_starts + args.timing_warmup

    class StartTimer(BaseCallback):
        """Starts the timer after step ``start_at``."""

        def _on_step(self) -> bool:
            if self.num_timesteps == start_at:
                timer.start()
            return True

    env = common.make_env(args)
    act_dim = env.action_space.shape[0]
    model = TD3(
        "MlpPolicy", env,
        learning_rate=args.lr,
        buffer_size=args.steps,
        learning_starts=args.learning_starts,
        batch_size=args.batch_size,
        tau=args.tau,
        gamma=args.gamma,
        train_freq=1,
        gradient_steps=1,
        action_noise=NormalActionNoise(np.zeros(act_dim), args.exploration_noise * np.ones(act_dim)),
        policy_delay=args.policy_delay,
        target_policy_noise=args.policy_noise,
        target_noise_clip=args.noise_clip,
        policy_kwargs={"net_arch": list(args.net)},
        seed=args.seed,
        device="cpu",
        verbose=0,
    )
    model.learn(total_timesteps=args.steps, callback=StartTimer())
    timer.stop()

    def greedy(o: np.ndarray) -> np.ndarray:
        return model.predict(o, deterministic=True)[0]

    print(common.result_line("sb3", args, timer, common.evaluate(args, greedy)), flush=True)


if __name__ == "__main__":
    main()
