"""A policy over the spec-graph observation (``observation_mode="graph"``): one net for any spec.

The flat observation has one block per spec node in ``spec.node_ids`` order, so a net trained
on it means nothing on another spec. The graph observation's features mean the same across
specs (kind of formula, status, "relevant now", the robots and regions a leaf names, and the
*advance table*: bit (r, g) of a pending leaf is set when robot r standing in region g makes it
advance now). This net reads them so that it can transfer:

- **nodes**: an MLP on each node's features, then ``layers`` rounds of message passing along
  the tree (each node adds an MLP of itself, its parent, the mean of its children and the mean
  of all nodes). Padding rows (``node_mask == 0``) are zeroed after every layer and never
  send messages, so they change nothing (tested).
- **robots**: an MLP on each robot's features, plus a message from every other robot: an MLP
  of where it is relative to this one (dx, dy, distance) and of its features (its option, its
  ``blocked`` bit), summed over the others. On a map with node capacity this is what shows
  who is in whose way; the mean of the others' embeddings alone did not (robots jammed).
- **pointer head**, per (robot r, region g): the sum over nodes of ``adv[node, r, g]`` times a
  projection of the node (the direct "this helps now" signal, weighted by what the node is),
  an attention from a (robot, region) query over the nodes, the robot's distance to g, its
  ``ahead`` bit for g (the next step toward g is into a full node), and a pooled context go
  through an MLP to the logit of action ``g + 1`` ("go to region g"); a
  second MLP of (robot, context) gives the logit of action 0 ("stay"). The region is a learned
  embedding of its index (the map is fixed per policy).
- **value**: an MLP of the masked mean and max of the nodes, the root and the mean robot.

``GraphActorCriticPolicy`` puts it into sb3-contrib's ``MaskablePPO``: its logits are the
flat ``MultiDiscrete([G + 1] * R)`` logits the masked distribution wants, so the env's
``action_mask`` is enforced as for the flat policy (an action the mask forbids has
probability 0). It needs actions ``0 .. G`` per robot (``action_mode="option"`` or
``"region"``).

Where the blocks are inside the feature rows is a ``GraphLayout``; ``GraphLayout.default``
follows the contract's order (the advance table is the last ``R * G`` node features; the robot
rows are region one-hot, x, y, distances, ..., and end with the ``ahead`` block and
``named``), and the env can give its own.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from sb3_contrib.common.maskable.distributions import make_masked_proba_distribution
from sb3_contrib.common.maskable.policies import MaskableActorCriticPolicy
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

from hltl_env.errors import HLTLError

GRAPH_KEYS = ("nodes", "node_mask", "parent", "robots", "action_mask")


@dataclass(frozen=True)
class GraphLayout:
    """Sizes and where the policy's two direct signals sit in the feature rows."""

    robots: int           # R
    regions: int          # G
    node_features: int    # F
    robot_features: int   # Fr
    advance_start: int    # node features [advance_start, + R * G): the advance table, r-major
    distance_start: int   # robot features [distance_start, + G): distance to each region
    xy_start: int         # robot features [xy_start, + 2): x, y in [0, 1]
    ahead_start: int      # robot features [ahead_start, + G): next step toward g is blocked

    @classmethod
    def default(cls, robots: int, regions: int, node_features: int,
                robot_features: int) -> GraphLayout:
        """The contract's order (``envs.graph``): advance table last; robot rows start with
        G + 2 columns (region one-hot, x, y), then the G distances, and end with the G
        ``ahead`` columns and ``named``."""
        return cls(robots, regions, node_features, robot_features,
                   node_features - robots * regions, regions + 2, regions,
                   robot_features - 1 - regions)

    @classmethod
    def from_space(cls, space: spaces.Dict, **given: int) -> GraphLayout:
        """The layout of a graph observation space (``given``: ``regions`` and the
        ``*_start`` fields where the env states them)."""
        missing = [k for k in GRAPH_KEYS if k not in space.spaces]
        if missing:
            raise HLTLError(f"the graph policy needs a graph observation (observation_mode="
                            f"'graph') with keys {list(GRAPH_KEYS)}; missing {missing}")
        _, F = space["nodes"].shape
        R, Fr = space["robots"].shape
        n = space["action_mask"].shape[0] // R
        G = int(given.get("regions", n - 1))
        out = cls.default(R, G, F, Fr)
        out = cls(**{**asdict(out), **{k: int(v) for k, v in given.items()}})
        out.check(n)
        return out

    def check(self, actions_per_robot: int) -> None:
        R, G = self.robots, self.regions
        if actions_per_robot != G + 1:
            raise HLTLError(f"the graph policy scores 'stay' and one action per region, so it "
                            f"needs {G + 1} actions per robot (action_mode='option' or "
                            f"'region'); the env has {actions_per_robot}")
        if not 0 <= self.advance_start <= self.node_features - R * G:
            raise HLTLError(f"advance table [{self.advance_start}, +{R * G}) does not fit in "
                            f"{self.node_features} node features")
        for name, at, width in (("distances", self.distance_start, G),
                                ("x, y", self.xy_start, 2), ("ahead", self.ahead_start, G)):
            if not 0 <= at <= self.robot_features - width:
                raise HLTLError(f"robot {name} [{at}, +{width}) do not fit in "
                                f"{self.robot_features} robot features")


def _mlp(i: int, h: int, o: int) -> nn.Sequential:
    return nn.Sequential(nn.Linear(i, h), nn.ReLU(), nn.Linear(h, o))


class _TreeLayer(nn.Module):
    """h + MLP(h, parent's h, mean of the children's h, mean of all nodes' h).

    The first layer is applied to h before the gathers (a linear map commutes with them), so
    no (B, K, 4d) input is built; parent and children go by index (``gather`` and
    ``scatter_add``), O(K) per node set, not a (K, K) matrix product."""

    def __init__(self, d: int):
        super().__init__()
        self.d = d
        self.proj = nn.Linear(d, 3 * d)  # self, as parent, as child
        self.pool = nn.Linear(d, d, bias=False)
        self.out = nn.Linear(d, d)
        self.norm = nn.LayerNorm(d)

    def forward(self, h: th.Tensor, tree: tuple[th.Tensor, ...], pooled: th.Tensor,
                mask: th.Tensor) -> th.Tensor:
        up_of, has_parent, inv_children = tree
        own, up, down = self.proj(h).split(self.d, -1)
        from_parent = up.gather(1, up_of) * has_parent
        from_children = th.zeros_like(down).scatter_add_(1, up_of, down * has_parent)
        x = own + from_parent + from_children * inv_children + self.pool(pooled).unsqueeze(1)
        return self.norm(h + self.out(th.relu(x))) * mask


class GraphNet(nn.Module):
    """Logits ``(B, R * (G + 1))`` and values ``(B,)`` from batched graph observations."""

    def __init__(self, layout: GraphLayout, d: int = 64, layers: int = 3):
        super().__init__()
        self.layout = L = layout
        R, G = L.robots, L.regions
        self.d = d
        self.node_in = _mlp(L.node_features, d, d)
        self.tree = nn.ModuleList(_TreeLayer(d) for _ in range(layers))
        self.robot_in = _mlp(L.robot_features, d, d)
        self.pair_where = nn.Linear(3, d)                # (dx, dy, distance) of another robot
        self.pair_who = nn.Linear(d, d, bias=False)      # ... and its embedding
        self.pair_out = nn.Linear(d, d)
        self.robot_mix = _mlp(2 * d, d, d)
        self.region = nn.Parameter(th.randn(G, d) * 0.1)
        # the pair head's first layer, split by input so nothing (B, R, G, 5d) is built:
        # hidden = relu(W_r robot + W_g region + W_p context + helps + attention + w * scalars)
        self.q_robot, self.q_region = nn.Linear(d, d), nn.Linear(d, d, bias=False)
        self.key = nn.Linear(d, d)
        self.val = nn.Linear(d, d, bias=False)        # attention value, in hidden units
        self.adv_proj = nn.Linear(d, d, bias=False)   # what an advancing node adds, in hidden units
        self.adv_bias = nn.Parameter(th.tensor(1.0))
        self.h_robot, self.h_region = nn.Linear(d, d), nn.Linear(d, d, bias=False)
        self.h_context = nn.Linear(d, d, bias=False)
        # (number of advancing nodes, distance, ahead)
        self.h_scalars = nn.Linear(3, d, bias=False)
        self.go_out = nn.Linear(d, 1)
        self.stay = _mlp(2 * d, d, 1)
        self.value = _mlp(4 * d, d, 1)
        for head in (self.go_out, self.stay[-1]):  # near-uniform policy at the start
            nn.init.orthogonal_(head.weight, 0.01)
            nn.init.zeros_(head.bias)
        self._R, self._G = R, G
        self.register_buffer("_not_self", (1.0 - th.eye(R))[None, :, :, None],
                             persistent=False)

    def encode(self, obs: dict[str, th.Tensor]) -> tuple[th.Tensor, ...]:
        nodes = obs["nodes"].float()
        mask = obs["node_mask"].float().unsqueeze(-1)            # (B, K, 1)
        B, K, _ = nodes.shape
        parent = obs["parent"].long().clamp(-1, K - 1)
        has_parent = (parent >= 0).unsqueeze(-1).float() * mask  # root and padding: none
        up_of = parent.clamp(min=0).unsqueeze(-1).expand(B, K, self.d)
        count = th.zeros(B, K, 1).scatter_add_(1, up_of[..., :1], has_parent)  # children
        tree = (up_of, has_parent, 1.0 / count.clamp(min=1.0))
        n_real = mask.sum(1).clamp(min=1.0)                      # (B, 1)
        h = self.node_in(nodes) * mask
        for layer in self.tree:
            h = layer(h, tree, h.sum(1) / n_real, mask)
        return h, mask, n_real

    def robots(self, robots: th.Tensor) -> th.Tensor:
        """Robot embeddings (B, R, d): own features plus the others' messages."""
        R, x0 = self._R, self.layout.xy_start
        r = self.robot_in(robots)
        if R == 1:
            return r + self.robot_mix(th.cat([r, th.zeros_like(r)], -1))
        xy = robots[..., x0:x0 + 2]
        rel = xy[:, None, :, :] - xy[:, :, None, :]              # [b, i, j]: j seen from i
        where = th.cat([rel, rel.abs().sum(-1, keepdim=True)], -1) * 10.0
        msg = th.relu(self.pair_where(where) + self.pair_who(r)[:, None, :, :])
        others = (self.pair_out(msg) * self._not_self).sum(2) / (R - 1)
        return r + self.robot_mix(th.cat([r, others], -1))

    def forward(self, obs: dict[str, th.Tensor]) -> tuple[th.Tensor, th.Tensor]:
        L, R, G, d = self.layout, self._R, self._G, self.d
        obs = trim_padding(obs)
        h, mask, n_real = self.encode(obs)
        B, K, _ = h.shape
        pooled = h.sum(1) / n_real                               # (B, d)
        peak = h.masked_fill(mask == 0, -1e4).amax(1)
        robots = obs["robots"].float()
        r = self.robots(robots)                                  # (B, R, d)
        # the advance table of every node as (B, R * G, K), r-major; 0 for padding
        a0, RG = L.advance_start, R * G
        adv = (obs["nodes"][..., a0:a0 + RG].float() * mask).transpose(1, 2)
        # attention scores (q_robot + q_region) . key, as two small products, not a (B, R, G, d)
        # query; plus the advance bias; padding masked out
        key = self.key(h).transpose(1, 2)                        # (B, d, K)
        scores = (th.bmm(self.q_robot(r), key).unsqueeze(2)      # (B, R, 1, K)
                  + th.matmul(self.q_region(self.region), key).unsqueeze(1)).reshape(B, RG, K)
        scores = scores / math.sqrt(d) + self.adv_bias * adv
        scores = scores.masked_fill(mask.transpose(1, 2) == 0, -1e4)
        # hidden = W_r robot + W_g region + W_p context + w * (distance, ahead)
        #          + sum_k adv[k] (adv_proj(h_k) + w_n)   (the helps and the count of them)
        #          + attention context
        s0, e0 = L.distance_start, L.ahead_start
        scalars = th.stack([robots[..., s0:s0 + G], robots[..., e0:e0 + G]], -1)  # (B, R, G, 2)
        w_n, w_scalars = self.h_scalars.weight[:, 0], self.h_scalars.weight[:, 1:]
        base = ((self.h_robot(r) + self.h_context(pooled).unsqueeze(1)).unsqueeze(2)
                + self.h_region(self.region)).reshape(B * RG, d)
        hidden = th.addmm(base, scalars.reshape(B * RG, 2), w_scalars.t()).view(B, RG, d)
        hidden = th.baddbmm(hidden, adv, self.adv_proj(h) + w_n)
        hidden = th.baddbmm(hidden, scores.softmax(-1), self.val(h))
        go = self.go_out(th.relu(hidden)).view(B, R, G)
        stay = self.stay(th.cat([r, pooled[:, None, :].expand(B, R, d)], -1))  # (B, R, 1)
        logits = th.cat([stay, go], -1).reshape(B, R * (G + 1))
        value = self.value(th.cat([pooled, peak, h[:, 0], r.mean(1)], -1)).squeeze(-1)
        return logits, value


def trim_padding(obs: dict[str, th.Tensor]) -> dict[str, th.Tensor]:
    """The batch without the node rows that are padding in every observation of it.

    Real nodes are rows ``0 .. n - 1`` (breadth-first, then padding), so cutting at the batch's
    largest ``n`` drops only padding, which changes no output (tested); it saves the compute
    of the padded rows when the batch's specs are small."""
    real = obs["node_mask"]
    k = max(int(real.sum(1).max()), 1) if real.numel() else 1
    if k >= real.shape[1]:
        return obs
    return {**obs, "nodes": obs["nodes"][:, :k], "node_mask": real[:, :k],
            "parent": obs["parent"][:, :k]}


class _GraphObs(BaseFeaturesExtractor):
    """Passes the (preprocessed) graph ``Dict`` through; ``GraphNet`` does the work."""

    def __init__(self, observation_space: spaces.Dict):
        super().__init__(observation_space, features_dim=1)

    def forward(self, observations: dict[str, th.Tensor]) -> dict[str, th.Tensor]:
        return observations


class GraphActorCriticPolicy(MaskableActorCriticPolicy):
    """``MaskablePPO`` policy whose masked ``MultiDiscrete`` logits and value come from
    ``GraphNet`` (module docstring). ``policy_kwargs``: ``d`` (width), ``layers`` (tree
    rounds), ``layout`` (``GraphLayout`` fields the env states, e.g. ``advance_start``)."""

    def __init__(self, observation_space: spaces.Dict, action_space: spaces.Space,
                 lr_schedule: Any, d: int = 64, layers: int = 3,
                 layout: dict[str, int] | None = None, **kwargs: Any):
        if not isinstance(action_space, spaces.MultiDiscrete):
            raise HLTLError(f"the graph policy acts on the joint MultiDiscrete action, got "
                            f"{action_space}")
        self.graph_d, self.graph_layers = int(d), int(layers)
        self.graph_layout = GraphLayout.from_space(observation_space, **(layout or {}))
        if len(set(action_space.nvec.tolist())) != 1 or len(action_space.nvec) != \
                self.graph_layout.robots:
            raise HLTLError(f"the graph policy needs one equal Discrete per robot, got "
                            f"{action_space}")
        self.graph_layout.check(int(action_space.nvec[0]))
        kwargs.pop("features_extractor_class", None)
        super().__init__(observation_space, action_space, lr_schedule,
                         features_extractor_class=_GraphObs, **kwargs)

    def _build(self, lr_schedule: Any) -> None:
        self.net = GraphNet(self.graph_layout, self.graph_d, self.graph_layers)
        self.action_dist = make_masked_proba_distribution(self.action_space)
        self.optimizer = self.optimizer_class(self.parameters(), lr=lr_schedule(1),
                                              **self.optimizer_kwargs)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(d=self.graph_d, layers=self.graph_layers,
                    layout={k: v for k, v in asdict(self.graph_layout).items()
                            if k == "regions" or k.endswith("_start")})
        return data

    def _run(self, obs: Any, action_masks: Any = None):
        logits, values = self.net(self.extract_features(obs))
        dist = self.action_dist.proba_distribution(action_logits=logits)
        if action_masks is not None:
            dist.apply_masking(action_masks)
        return dist, values.unsqueeze(-1)

    def forward(self, obs: Any, deterministic: bool = False, action_masks: Any = None):
        dist, values = self._run(obs, action_masks)
        actions = dist.get_actions(deterministic=deterministic)
        log_prob = dist.log_prob(actions)
        return actions.reshape((-1, *self.action_space.shape)), values, log_prob

    def evaluate_actions(self, obs: Any, actions: th.Tensor, action_masks: Any = None):
        dist, values = self._run(obs, action_masks)
        return values, dist.log_prob(actions), dist.entropy()

    def get_distribution(self, obs: Any, action_masks: Any = None):
        return self._run(obs, action_masks)[0]

    def predict_values(self, obs: Any) -> th.Tensor:
        return self.net(self.extract_features(obs))[1].unsqueeze(-1)


def graph_space(max_nodes: int, robots: int, regions: int, node_features: int,
                robot_features: int) -> spaces.Dict:
    """A graph observation space of the contract's shapes (for tests and synthetic batches)."""
    K, R = max_nodes, robots
    return spaces.Dict({
        "nodes": spaces.Box(0, 1, (K, node_features), np.float32),
        "node_mask": spaces.Box(0, 1, (K,), np.int8),
        "parent": spaces.Box(-1, K - 1, (K,), np.int64),
        "robots": spaces.Box(0, 1, (R, robot_features), np.float32),
        "action_mask": spaces.Box(0, 1, (R * (regions + 1),), np.int8)})
