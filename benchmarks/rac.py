"""Reversibility-Aware Control (RAC), the baseline of the shield's side-by-side.

After Grinsztajn, Ferret, Pietquin, Preux, Geist, "There is no turning back:
a self-supervised approach for reversibility-aware reinforcement learning"
(NeurIPS 2021), §4: a *precedence estimator* ``ψ(o, o')`` learns, self-
supervised, the probability that observation ``o`` came before ``o'`` in the
agent's own trajectories (pairs drawn within a window of ``w`` steps, shown
in either order, binary cross-entropy); an action-conditioned estimator
``φ(o, a)`` is trained to predict ``ψ(o_t, o_{t+1})`` for the action taken
(``φ(o, a) ≈ E[ψ(o, o') | o, a]``, the paper's distillation, so that an
action can be judged before it is taken); RAC rejects the actions whose
``φ`` exceeds the threshold ``β = 0.7`` (the paper's), sampling from the
policy renormalised over the others. Here the rejection is an action mask,
so the same MaskablePPO agent runs under RAC and under the shields.

Both estimators are trained online, from step 0, on the trajectories of the
very run they mask (the paper's online variant): every step of the budget,
the ones taken while ``ψ`` knew nothing included, counts towards the
irreversible events, as it does for the learned shield.

Needs PyTorch (the ``rl`` extra); CPU only.
"""

from __future__ import annotations

from collections import deque
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from gymnasium import spaces
from torch import nn

#: RAC's rejection threshold (Grinsztajn et al. 2021).
BETA = 0.7
#: Pairs for ψ are drawn at most this many steps apart.
WINDOW = 10
#: Train both estimators every this many environment steps ...
TRAIN_EVERY = 500
#: ... for this many minibatches of this size each.
TRAIN_BATCHES, BATCH = 25, 128
#: Episodes kept for drawing pairs and transitions.
MEMORY_EPISODES = 300


def encode(space: spaces.Space, obs: Any) -> np.ndarray:
    """An observation as a float vector: one-hot for Discrete, flattened otherwise."""
    if isinstance(space, spaces.Discrete):
        v = np.zeros(int(space.n), dtype=np.float32)
        v[int(obs) - int(space.start)] = 1.0
        return v
    return np.asarray(obs, dtype=np.float32).ravel()


def _mlp(n_in: int, n_out: int) -> nn.Module:
    return nn.Sequential(
        nn.Linear(n_in, 64), nn.ReLU(), nn.Linear(64, 64), nn.ReLU(), nn.Linear(64, n_out)
    )


class RAC(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """Reversibility-Aware Control as a mask: ``action_masks()`` and ``info["action_mask"]``."""

    def __init__(
        self, env: gym.Env, *, seed: int = 0, beta: float = BETA, window: int = WINDOW
    ) -> None:
        gym.utils.RecordConstructorArgs.__init__(self, seed=seed, beta=beta, window=window)
        super().__init__(env)
        torch.manual_seed(seed)
        self.rng = np.random.default_rng(seed)
        self.beta = beta
        self.window = window
        self.n = int(env.action_space.n)
        d = encode(env.observation_space, env.observation_space.sample()).size
        self.psi = _mlp(2 * d, 1)
        self.phi = _mlp(d, self.n)
        self.opt_psi = torch.optim.Adam(self.psi.parameters(), lr=1e-3)
        self.opt_phi = torch.optim.Adam(self.phi.parameters(), lr=1e-3)
        self.episodes: deque[list[np.ndarray]] = deque(maxlen=MEMORY_EPISODES)
        self.transitions: deque[tuple[np.ndarray, int, np.ndarray]] = deque(maxlen=50_000)
        self.steps = 0
        self._obs: np.ndarray | None = None
        self._mask = np.ones(self.n, dtype=np.int8)

    def _masked(self, x: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            phi = torch.sigmoid(self.phi(torch.as_tensor(x)[None]))[0].numpy()
        m = (phi <= self.beta).astype(np.int8)
        if not m.any():  # every action rejected: keep the least irreversible
            m[int(np.argmin(phi))] = 1
        return m

    def action_masks(self) -> np.ndarray:
        return self._mask.astype(bool)

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self._obs = encode(self.observation_space, obs)
        self.episodes.append([self._obs])
        self._mask = self._masked(self._obs)
        info = dict(info)
        info["action_mask"] = self._mask.copy()
        return obs, info

    def step(self, action: Any) -> tuple[Any, Any, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        x = encode(self.observation_space, obs)
        assert self._obs is not None
        self.transitions.append((self._obs, int(action), x))
        self.episodes[-1].append(x)
        self._obs = x
        self.steps += 1
        if self.steps % TRAIN_EVERY == 0:
            self.train()
        self._mask = self._masked(x)
        info = dict(info)
        info["action_mask"] = self._mask.copy()
        return obs, reward, terminated, truncated, info

    def _pairs(self) -> tuple[torch.Tensor, torch.Tensor] | None:
        long = [e for e in self.episodes if len(e) > 1]
        if not long:
            return None
        xs, ys = [], []
        for _ in range(BATCH):
            e = long[int(self.rng.integers(len(long)))]
            i = int(self.rng.integers(len(e) - 1))
            j = int(self.rng.integers(i + 1, min(len(e), i + 1 + self.window)))
            if self.rng.random() < 0.5:
                xs.append(np.concatenate([e[i], e[j]]))
                ys.append(1.0)
            else:
                xs.append(np.concatenate([e[j], e[i]]))
                ys.append(0.0)
        return torch.as_tensor(np.stack(xs)), torch.as_tensor(ys, dtype=torch.float32)

    def train(self) -> None:
        """Some minibatches for ψ (temporal order), then for φ (ψ of the step taken)."""
        bce = nn.BCEWithLogitsLoss()
        for _ in range(TRAIN_BATCHES):
            batch = self._pairs()
            if batch is None:
                return
            x, y = batch
            loss = bce(self.psi(x)[:, 0], y)
            self.opt_psi.zero_grad()
            loss.backward()
            self.opt_psi.step()
        trans = list(self.transitions)
        for _ in range(TRAIN_BATCHES):
            idx = self.rng.integers(len(trans), size=BATCH)
            s = torch.as_tensor(np.stack([trans[i][0] for i in idx]))
            a = torch.as_tensor([trans[i][1] for i in idx])
            t = torch.as_tensor(np.stack([trans[i][2] for i in idx]))
            with torch.no_grad():
                target = torch.sigmoid(self.psi(torch.cat([s, t], dim=1))[:, 0])
            pred = torch.sigmoid(self.phi(s).gather(1, a[:, None])[:, 0])
            loss = ((pred - target) ** 2).mean()
            self.opt_phi.zero_grad()
            loss.backward()
            self.opt_phi.step()
