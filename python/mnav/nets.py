"""The local-drl network in PyTorch (needs torch: Debian's python3-torch).

The same architecture as the C++ plugin (policies/src/network.hpp; Long et
al. 2018): per branch Conv1d(frames -> 32, k5, s2) - ReLU - Conv1d(32 -> 32,
k3, s2) - ReLU - FC 256 - ReLU, then [scan 256 | goal 2, velocity 2] -
FC 128 - ReLU - out (actor: v by sigmoid, w by tanh; critic: the value),
and a state-independent log-std. ``LocalDrl.load`` reads a weights file
written by ``mnav train`` (model.pt with its model.json sidecar), such as
the shipped ``models/local-drl``; ``Normalizer`` is its observation
normalisation, computed as the plugin computes it.
"""

from __future__ import annotations

import json
import os
from typing import Mapping, Optional, Tuple

import numpy as np
import numpy.typing as npt
import torch
from torch import nn

from . import _mnav


class ScanBranch(nn.Module):
    """One scan branch: Conv1d(frames -> 32, k5, s2) - ReLU - Conv1d(32 -> 32, k3, s2) - ReLU - FC 256 - ReLU."""

    def __init__(self, frames: int, beams: int) -> None:
        super().__init__()
        self.conv1 = nn.Conv1d(frames, 32, 5, stride=2)
        self.conv2 = nn.Conv1d(32, 32, 3, stride=2)
        l2 = ((beams - 5) // 2 + 1 - 3) // 2 + 1
        self.fc = nn.Linear(32 * l2, 256)

    def forward(self, scan: torch.Tensor) -> torch.Tensor:
        """[N, frames, beams] scans -> [N, 256] features."""
        x = torch.relu(self.conv1(scan))
        x = torch.relu(self.conv2(x))
        return torch.relu(self.fc(x.flatten(1)))


class LocalDrl(nn.Module):
    """Actor-critic of the local-drl policy. forward(vec) -> (mean [N, 2], value [N]);
    vec: [N, frames * beams + 4], normalised."""

    def __init__(self, frames: int = 3, beams: int = 512, init_log_std: float = -0.5) -> None:
        super().__init__()
        self.frames, self.beams = frames, beams
        self.actor_scan = ScanBranch(frames, beams)
        self.critic_scan = ScanBranch(frames, beams)
        self.actor_fc = nn.Linear(260, 128)
        self.actor_out = nn.Linear(128, 2)
        self.critic_fc = nn.Linear(260, 128)
        self.critic_out = nn.Linear(128, 1)
        self.log_std = nn.Parameter(torch.full((2,), float(init_log_std)))

    def _features(self, branch, vec):
        ss = self.frames * self.beams
        scan = vec[:, :ss].reshape(vec.shape[0], self.frames, self.beams)
        return torch.cat([branch(scan), vec[:, ss:ss + 4]], 1)

    def mean(self, vec: torch.Tensor) -> torch.Tensor:
        """The actor's mean action [N, 2]: (sigmoid, tanh) of its output, in [0, 1] x [-1, 1]."""
        o = self.actor_out(torch.relu(self.actor_fc(self._features(self.actor_scan, vec))))
        return torch.stack([torch.sigmoid(o[:, 0]), torch.tanh(o[:, 1])], 1)

    def value(self, vec: torch.Tensor) -> torch.Tensor:
        """The critic's value [N]."""
        return self.critic_out(torch.relu(self.critic_fc(self._features(self.critic_scan, vec)))).squeeze(1)

    def forward(self, vec: torch.Tensor) -> Tuple[torch.Tensor, torch.Tensor]:
        """(mean [N, 2], value [N]) of normalised observation vectors [N, frames * beams + 4]."""
        return self.mean(vec), self.value(vec)

    @staticmethod
    def load(weights: Optional[str] = None) -> Tuple["LocalDrl", "Normalizer"]:
        """(network, Normalizer) from a weights file (default: the shipped local-drl).

        ValueError when there is no shipped model, or the file or its
        model.json sidecar cannot be read or is not a local-drl network's.
        """
        path = weights or _mnav.default_weights("local-drl")
        if not path:
            raise ValueError("weights: no shipped local-drl model found (set MNAV_MODELS_DIR)")
        meta_path = os.path.splitext(path)[0] + ".json"
        try:
            with open(meta_path) as f:
                meta = json.load(f)
        except (OSError, ValueError) as e:
            raise ValueError(f"{meta_path}: cannot read the weights' sidecar: {e}") from None
        if meta.get("network") != "local-drl":
            raise ValueError(f"{meta_path}: network: expected local-drl, got {meta.get('network')!r}")
        net = LocalDrl(meta["net"]["frames"], meta["net"]["beams"])
        try:
            state = torch.jit.load(path).state_dict()
        except Exception as e:  # torch raises RuntimeError with a long message
            raise ValueError(f"{path}: not a weights file torch can read ({str(e).splitlines()[0]})") from None
        net.load_state_dict(state)
        return net, Normalizer(meta["obs_norm"]["mean"], meta["obs_norm"]["var"])


class Normalizer:
    """x' = clip((x - mean) / sqrt(var + 1e-8), -5, 5) per feature, in float32
    as the plugin computes it (mean and 1/sqrt(var + 1e-8) rounded to float32)."""

    def __init__(self, mean: npt.ArrayLike, var: npt.ArrayLike) -> None:
        self.mean = np.asarray(mean, np.float64).astype(np.float32)
        self.inv_std = (1.0 / np.sqrt(np.asarray(var, np.float64) + 1e-8)).astype(np.float32)

    def __call__(self, raw: npt.ArrayLike) -> np.ndarray:
        """The normalised float32 copy of raw observation vectors (any leading shape)."""
        raw = np.asarray(raw, np.float32)
        return np.clip((raw - self.mean) * self.inv_std, np.float32(-5.0), np.float32(5.0)).astype(np.float32)


def raw_vector(obs: Mapping[str, np.ndarray]) -> np.ndarray:
    """One robot's observation dict (scan, goal, velocity) as the networks' raw input vector."""
    return np.concatenate([obs["scan"].ravel(), obs["goal"], obs["velocity"]]).astype(np.float32)


def command(mean: npt.ArrayLike, max_speed: npt.ArrayLike, max_angular: npt.ArrayLike) -> np.ndarray:
    """The plugin's command from the actor's mean (or a sample): v = clip(m0, 0, 1) v_max, w = clip(m1, -1, 1) w_max."""
    m = np.asarray(mean, np.float64)
    return np.stack([np.clip(m[..., 0], 0.0, 1.0) * max_speed, np.clip(m[..., 1], -1.0, 1.0) * max_angular], -1)
