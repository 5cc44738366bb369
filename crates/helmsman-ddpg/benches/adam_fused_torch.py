"""Reference timing: one Adam step over a 12-member population's parameters, as
separate element-wise passes (the way helmsman-ddpg's Adam runs through tch) and as
libtorch's fused CPU kernel (`torch._fused_adam_`, which the tch bindings do not expose).

The parameter blocks are those of the population bench (`benches/update.rs`): per member
an actor 8-400-300-1 and two critics with the action entering the 300-unit layer,
373 803 parameters, stacked over 12 members. Prints the median milliseconds per step
of each variant at 1 and 2 threads.

    python3 benches/adam_fused_torch.py        # from crates/helmsman-ddpg

The PyTorch wheel that xtask provisions is put on the import path as in
`benches/ddpg_update_torch.py`; build the CUDA stand-ins first if its CUDA libraries are
absent (see that script).
"""

import os
import statistics
import sys
import time

_ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", ".."))
sys.path.insert(0, os.environ.get("LIBTORCH", os.path.join(_ROOT, "target", "libtorch")))
sys.setdlopenflags(os.RTLD_LAZY | os.RTLD_GLOBAL)
import torch  # noqa: E402

MEMBERS = 12
# w1, b1, w2 (+ w2u for a critic), b2, w3, b3 of the actor and the two critics.
BLOCKS = [8 * 400, 400, 400 * 300, 300, 300, 1] + 2 * [8 * 400, 400, 400 * 300 + 300, 300, 300, 1]
BETA1, BETA2, EPS, LR = 0.9, 0.999, 1e-8, 1e-3


def state():
    params = [torch.randn(MEMBERS * n) for n in BLOCKS]
    grads = [torch.randn_like(p) for p in params]
    m = [torch.zeros_like(p) for p in params]
    v = [torch.zeros_like(p) for p in params]
    return params, grads, m, v


def passes(params, grads, m, v, step):
    bc1, bc2 = 1 - BETA1**step, (1 - BETA2**step) ** 0.5
    for p, g, mm, vv in zip(params, grads, m, v):
        mm.lerp_(g, 1 - BETA1)
        vv.mul_(BETA2).addcmul_(g, g, value=1 - BETA2)
        denom = vv.sqrt().div_(bc2).add_(EPS)
        p.addcdiv_(mm, denom, value=-LR / bc1)


def fused(params, grads, m, v, steps):
    for s in steps:
        s.add_(1)
    torch._fused_adam_(params, grads, m, v, [], steps, lr=LR, beta1=BETA1, beta2=BETA2,
                       weight_decay=0.0, eps=EPS, amsgrad=False, maximize=False)


def median_ms(f, reps=20, samples=7):
    for _ in range(3):
        f()
    times = []
    for _ in range(samples):
        t = time.perf_counter()
        for _ in range(reps):
            f()
        times.append((time.perf_counter() - t) / reps * 1e3)
    return statistics.median(times)


def main():
    n = MEMBERS * sum(BLOCKS)
    for threads in (1, 2):
        torch.set_num_threads(threads)
        p, g, m, v = state()
        counter = [0]

        def step_passes():
            counter[0] += 1
            passes(p, g, m, v, counter[0])

        steps = [torch.tensor(0.0) for _ in p]
        print(f"adam passes threads={threads}: ms={median_ms(step_passes):.2f} ({n} parameters)")
        print(f"adam fused threads={threads}: ms={median_ms(lambda: fused(p, g, m, v, steps)):.2f}")


if __name__ == "__main__":
    main()
