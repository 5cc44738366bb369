"""TD3 in one file, in the style of CleanRL's ``td3_continuous_action.py``: an ``Args``
dataclass, an actor and a Q-network as plain ``nn.Module``s, two critics and their
targets, one Adam over both critics, and a single loop that acts, stores, samples and
updates, in that order, every step. Part of ``cargo xtask bench trainers``; the
arguments, the schedule and the result line are those of ``td3_common.py``.

Differences from CleanRL's script, all on the side of a like-for-like comparison: one
environment instead of a one-environment vector (resets by hand, so the final
observation of a truncated episode is the stored ``next_obs``); a numpy replay buffer in
place of Stable-Baselines3's; argparse in place of tyro; no logging; the evaluation and
the timing of ``td3_common.py``.

    python td3_cleanrl.py --net 64-64 --seed 1 --steps 3000
"""

from __future__ import annotations

import random
import sys
from pathlib import Path
from typing import Sequence

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import td3_common as common  # noqa: E402


class ReplayBuffer:
    """Transitions in preallocated float32 arrays; uniform sampling with replacement."""

    def __init__(self, capacity: int, obs_dim: int, act_dim: int, rng: np.random.Generator):
        self.obs = np.zeros((capacity, obs_dim), np.float32)
        self.next_obs = np.zeros((capacity, obs_dim), np.float32)
        self.actions = np.zeros((capacity, act_dim), np.float32)
        self.rewards = np.zeros((capacity, 1), np.float32)
        self.dones = np.zeros((capacity, 1), np.float32)
        self.capacity, self.pos, self.full, self.rng = capacity, 0, False, rng

    def add(self, obs, next_obs, action, reward, terminated) -> None:
        i = self.pos
        self.obs[i], self.next_obs[i], self.actions[i] = obs, next_obs, action
        self.rewards[i], self.dones[i] = reward, float(terminated)
        self.pos = (i + 1) % self.capacity
        self.full = self.full or self.pos == 0

    def sample(self, batch_size: int, torch):
        n = self.capacity if self.full else self.pos
        idx = self.rng.integers(0, n, size=batch_size)
        return tuple(torch.from_numpy(a[idx]) for a in
                     (self.obs, self.actions, self.next_obs, self.dones, self.rewards))


def build(torch, obs_dim: int, act_dim: int, low: np.ndarray, high: np.ndarray,
          net: tuple[int, int]):
    """The actor and Q-network classes of the script (defined here, after torch is
    imported, so that the argument parsing never needs torch)."""
    nn, F = torch.nn, torch.nn.functional
    h1, h2 = net

    class QNetwork(nn.Module):
        def __init__(self):
            super().__init__()
            self.fc1 = nn.Linear(obs_dim + act_dim, h1)
            self.fc2 = nn.Linear(h1, h2)
            self.fc3 = nn.Linear(h2, 1)

        def forward(self, x, a):
            x = torch.cat([x, a], 1)
            return self.fc3(F.relu(self.fc2(F.relu(self.fc1(x)))))

    class Actor(nn.Module):
        def __init__(self):
            super().__init__()
            self.fc1 = nn.Linear(obs_dim, h1)
            self.fc2 = nn.Linear(h1, h2)
            self.fc_mu = nn.Linear(h2, act_dim)
            self.register_buffer("action_scale", torch.tensor((high - low) / 2.0, dtype=torch.float32))
            self.register_buffer("action_bias", torch.tensor((high + low) / 2.0, dtype=torch.float32))

        def forward(self, x):
            x = torch.tanh(self.fc_mu(F.relu(self.fc2(F.relu(self.fc1(x))))))
            return x * self.action_scale + self.action_bias

    return Actor, QNetwork


def soft_update(net, target, tau: float) -> None:
    for p, tp in zip(net.parameters(), target.parameters()):
        tp.data.copy_(tau * p.data + (1.0 - tau) * tp.data)


def main(argv: Sequence[str] | None = None) -> None:
    args = common.parse_args(argv, "CleanRL-style TD3 on helmsman/PathFollowing-v0")
    torch = common.import_torch(threads=1)
    F = torch.nn.functional
    print(common.versions(torch=torch.__version__), flush=True)

    random.seed(args.seed)
    np.random.seed(args.seed)
    torch.manual_seed(args.seed)
    rng = np.random.default_rng(args.seed)

    env = common.make_env(args)
    low, high = env.action_space.low, env.action_space.high
    obs_dim, act_dim = env.observation_space.shape[0], env.action_space.shape[0]
    Actor, QNetwork = build(torch, obs_dim, act_dim, low, high, args.net)
    actor, qf1, qf2 = Actor(), QNetwork(), QNetwork()
    target_actor, qf1_target, qf2_target = Actor(), QNetwork(), QNetwork()
    target_actor.load_state_dict(actor.state_dict())
    qf1_target.load_state_dict(qf1.state_dict())
    qf2_target.load_state_dict(qf2.state_dict())
    q_optimizer = torch.optim.Adam(list(qf1.parameters()) + list(qf2.parameters()), lr=args.lr)
    actor_optimizer = torch.optim.Adam(actor.parameters(), lr=args.lr)
    action_scale = actor.action_scale
    low_t, high_t = torch.tensor(low, dtype=torch.float32), torch.tensor(high, dtype=torch.float32)

    rb = ReplayBuffer(args.steps, obs_dim, act_dim, rng)
    timer = common.Timer()
    obs, _ = env.reset()
    for global_step in range(args.steps):
        # Act: random until learning starts, then the actor plus exploration noise.
        if global_step < args.learning_starts:
            action = rng.uniform(low, high)
        else:
            with torch.no_grad():
                a = actor(torch.as_tensor(obs, dtype=torch.float32).unsqueeze(0))[0]
                a += torch.normal(0.0, action_scale * args.exploration_noise)
                action = a.numpy().clip(low, high)

        next_obs, reward, terminated, truncated, _ = env.step(action)
        rb.add(obs, next_obs, action, reward, terminated)
        obs = env.reset()[0] if terminated or truncated else next_obs

        # Learn: one TD3 update per step once learning has started.
        if global_step >= args.learning_starts:
            b_obs, b_actions, b_next_obs, b_dones, b_rewards = rb.sample(args.batch_size, torch)
            with torch.no_grad():
                clipped_noise = (torch.randn_like(b_actions) * args.policy_noise).clamp(
                    -args.noise_clip, args.noise_clip) * action_scale
                next_actions = torch.max(torch.min(target_actor(b_next_obs) + clipped_noise, high_t), low_t)
                qf1_next = qf1_target(b_next_obs, next_actions)
                qf2_next = qf2_target(b_next_obs, next_actions)
                next_q = b_rewards + (1.0 - b_dones) * args.gamma * torch.min(qf1_next, qf2_next)
            qf_loss = F.mse_loss(qf1(b_obs, b_actions), next_q) + F.mse_loss(qf2(b_obs, b_actions), next_q)
            q_optimizer.zero_grad()
            qf_loss.backward()
            q_optimizer.step()

            if (global_step - args.learning_starts + 1) % args.policy_delay == 0:
                actor_loss = -qf1(b_obs, actor(b_obs)).mean()
                actor_optimizer.zero_grad()
                actor_loss.backward()
                actor_optimizer.step()
                soft_update(actor, target_actor, args.tau)
                soft_update(qf1, qf1_target, args.tau)
                soft_update(qf2, qf2_target, args.tau)

        if global_step + 1 == args.learning_starts + args.timing_warmup:
            timer.start()
    timer.stop()

    def greedy(o: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            return actor(torch.as_tensor(o, dtype=torch.float32).unsqueeze(0))[0].numpy()

    print(common.result_line("cleanrl", args, timer, common.evaluate(args, greedy)), flush=True)


if __name__ == "__main__":
    main()
