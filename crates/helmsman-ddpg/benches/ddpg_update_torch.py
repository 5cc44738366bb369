"""Reference timing: the same DDPG update as helmsman-ddpg in eager PyTorch.

Thesis networks (actor 8-400-300-1 tanh, critic with the action entering the second
layer), batch 64, torch.optim.Adam, soft target updates with tau, 2 CPU threads
(or the number given as the first argument).
Sampling a minibatch from a preallocated replay of 10 000 transitions is included,
as in the Rust `update` benchmark.

    python3 benches/ddpg_update_torch.py        # from crates/helmsman-ddpg

The PyTorch wheel that xtask provisions (<checkout>/target/libtorch, or $LIBTORCH) is
put on the import path by this script. If the wheel's CUDA libraries are absent, build
stand-ins first (the CPU path never calls them) and put them on the library path:

    bash benches/torch_cpu_stubs.sh
    LD_LIBRARY_PATH=../../target/torchstubs:$LD_LIBRARY_PATH python3 benches/ddpg_update_torch.py
"""

import copy
import os
import statistics
import sys
import time

_ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", ".."))
sys.path.insert(0, os.environ.get("LIBTORCH", os.path.join(_ROOT, "target", "libtorch")))

# Lazy binding, so that unused CUDA entry points need not resolve.
sys.setdlopenflags(os.RTLD_LAZY | os.RTLD_GLOBAL)
import torch  # noqa: E402
from torch import nn

torch.set_num_threads(int(sys.argv[1]) if len(sys.argv) > 1 else 2)
torch.manual_seed(0)
OBS, ACT, H1, H2, BATCH, N = 8, 1, 400, 300, 64, 10_000
GAMMA, TAU = 0.99, 1e-3


class Actor(nn.Module):
    def __init__(self):
        super().__init__()
        self.l1, self.l2, self.l3 = nn.Linear(OBS, H1), nn.Linear(H1, H2), nn.Linear(H2, ACT)

    def forward(self, x):
        return torch.tanh(self.l3(torch.relu(self.l2(torch.relu(self.l1(x))))))


class Critic(nn.Module):
    def __init__(self):
        super().__init__()
        self.l1 = nn.Linear(OBS, H1)
        self.l2x, self.l2u = nn.Linear(H1, H2), nn.Linear(ACT, H2, bias=False)
        self.l3 = nn.Linear(H2, 1)

    def forward(self, x, u):
        h1 = torch.relu(self.l1(x))
        return self.l3(torch.relu(self.l2x(h1) + self.l2u(u)))


actor, critic = Actor(), Critic()
actor_t, critic_t = copy.deepcopy(actor), copy.deepcopy(critic)
for p in list(actor_t.parameters()) + list(critic_t.parameters()):
    p.requires_grad_(False)
opt_a = torch.optim.Adam(actor.parameters(), lr=1e-4)
opt_c = torch.optim.Adam(critic.parameters(), lr=1e-3)

obs = torch.rand(N, OBS) * 2 - 1
act = torch.rand(N, ACT) * 2 - 1
rew = -torch.rand(N, 1)
nxt = torch.rand(N, OBS) * 2 - 1
term = torch.zeros(N, 1)


def update():
    i = torch.randint(0, N, (BATCH,))
    x, u, r, x2, d = obs[i], act[i], rew[i], nxt[i], term[i]
    with torch.no_grad():
        y = r + GAMMA * (1 - d) * critic_t(x2, actor_t(x2))
    loss_c = ((critic(x, u) - y) ** 2).mean()
    opt_c.zero_grad(set_to_none=True)
    loss_c.backward()
    opt_c.step()
    loss_a = -critic(x, actor(x)).mean()
    opt_a.zero_grad(set_to_none=True)
    loss_a.backward()
    opt_a.step()
    with torch.no_grad():
        for net, tgt in ((actor, actor_t), (critic, critic_t)):
            for p, pt in zip(net.parameters(), tgt.parameters()):
                pt.lerp_(p, TAU)


for _ in range(200):
    update()
samples = []
for _ in range(30):
    t = time.perf_counter()
    for _ in range(100):
        update()
    samples.append((time.perf_counter() - t) / 100 * 1e3)
print(f"torch {torch.__version__}, {torch.get_num_threads()} threads: "
      f"median {statistics.median(samples):.3f} ms per update "
      f"(min {min(samples):.3f}, max {max(samples):.3f}) over 30 x 100 updates")
