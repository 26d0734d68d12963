"""One PPO minibatch update in JAX (jit, CPU), the yardstick of `cinder bench learner`.

The same sizes and loss as cinder's update at Walker2d-v4's sizes: actor 17 -> 64 -> 64 -> 6
(tanh) with a state-independent log-std, critic 17 -> 64 -> 64 -> 1 (tanh), minibatch 64 drawn
from a 2048-step rollout (the gather is inside the jitted step, as cinder gathers its rows),
advantages standardised per minibatch,

    rho    = exp(log pi(a|s) - log pi_old(a|s))
    L      = -mean(min(rho*A, clip(rho, 1-eps, 1+eps)*A)) + 0.5*mean((V(s) - R)^2)

then backward and Adam (beta 0.9, 0.999, eps 1e-5, bias-corrected as PyTorch). No gradient
clipping (cinder clips to the global norm 0.5 as well, a few more ops). Prints the fastest of
`--rounds` passes of 32 minibatches, in microseconds per minibatch, as cinder does.
"""

import argparse
import time

import jax
import jax.numpy as jnp
import numpy as np

OBS, ACT, HIDDEN, N, MB = 17, 6, 64, 2048, 64
HALF_LOG_2PI = 0.9189385332046727


def mlp_init(key, sizes):
    layers = []
    for d_in, d_out in zip(sizes[:-1], sizes[1:]):
        key, sub = jax.random.split(key)
        layers.append((jax.random.normal(sub, (d_in, d_out)) / np.sqrt(d_in), jnp.zeros(d_out)))
    return layers


def mlp(layers, x):
    for w, b in layers[:-1]:
        x = jnp.tanh(x @ w + b)
    w, b = layers[-1]
    return x @ w + b


def loss_fn(params, obs, act, old_lp, ret, adv):
    mean = mlp(params["actor"], obs)
    log_std = params["log_std"]
    z = (act - mean) * jnp.exp(-log_std)
    log_prob = jnp.sum(-0.5 * z * z - log_std - HALF_LOG_2PI, axis=1)
    value = mlp(params["critic"], obs)[:, 0]
    adv = (adv - adv.mean()) / (adv.std(ddof=1) + 1e-8)
    ratio = jnp.exp(log_prob - old_lp)
    surrogate = jnp.minimum(ratio * adv, jnp.clip(ratio, 0.8, 1.2) * adv)
    return -surrogate.mean() + 0.5 * jnp.mean((value - ret) ** 2)


@jax.jit
def update(params, m, v, t, rollout, idx, lr):
    obs, act, old_lp, ret, adv = (x[idx] for x in rollout)
    grads = jax.grad(loss_fn)(params, obs, act, old_lp, ret, adv)
    t = t + 1
    m = jax.tree.map(lambda m, g: 0.9 * m + 0.1 * g, m, grads)
    v = jax.tree.map(lambda v, g: 0.999 * v + 0.001 * g * g, v, grads)
    c1, c2 = 1 - 0.9**t, 1 - 0.999**t
    params = jax.tree.map(
        lambda p, m, v: p - lr * (m / c1) / (jnp.sqrt(v / c2) + 1e-5), params, m, v
    )
    return params, m, v, t


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--rounds", type=int, default=20)
    rounds = parser.parse_args().rounds
    key = jax.random.PRNGKey(0)
    k1, k2 = jax.random.split(key)
    params = {
        "actor": mlp_init(k1, [OBS, HIDDEN, HIDDEN, ACT]),
        "critic": mlp_init(k2, [OBS, HIDDEN, HIDDEN, 1]),
        "log_std": jnp.zeros(ACT),
    }
    m = jax.tree.map(jnp.zeros_like, params)
    v = jax.tree.map(jnp.zeros_like, params)
    t = jnp.zeros((), jnp.int32)
    k = np.arange(N)
    rollout = tuple(
        jnp.asarray(x, jnp.float32)
        for x in (
            np.sin(np.arange(N * OBS) * 0.37).reshape(N, OBS),
            np.sin(np.arange(N * ACT) * 0.11).reshape(N, ACT),
            -5.0 + 0.1 * np.sin(k * 0.7),
            np.sin(k * 0.05) + 1.0,
            np.sin(k * 0.3),
        )
    )
    rng = np.random.default_rng(3)
    lr = jnp.float32(3e-4)
    orders = [jnp.asarray(rng.permutation(N).reshape(-1, MB)) for _ in range(4)]
    # Compile, and warm up.
    for idx in orders[0]:
        params, m, v, t = update(params, m, v, t, rollout, idx, lr)
    jax.block_until_ready(params)
    best = float("inf")
    for r in range(rounds):
        order = orders[r % len(orders)]
        start = time.perf_counter()
        for idx in order:
            params, m, v, t = update(params, m, v, t, rollout, idx, lr)
        jax.block_until_ready(params)
        best = min(best, (time.perf_counter() - start) / len(order))
    print(f"jax {jax.__version__} (jit, {jax.devices()[0].platform})")
    print(f"  minibatch-64 update     {best * 1e6:10.1f} µs")


if __name__ == "__main__":
    main()
