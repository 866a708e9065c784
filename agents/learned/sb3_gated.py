"""The ES policy's network as Stable-Baselines3 PPO and SAC policies, so that both can fine-tune a taught MLP.

Both actors compute the MLP of :mod:`beam_agents.learned.es_policy` (the observation and its products with the
arm's rate theta_dot in, a command relative to where the block is out):

    u = obs[2] + relative * tanh(w2 . tanh(W1 [z, g z] + b1) + b2),   z = clip((obs - mean) / std, -10, 10)

* :class:`GatedMlpPolicy` (PPO): ``u`` is the mean of a state-independent Gaussian (``log_std``, in
  action units); SB3 clips the sampled action to [-1, 1], as the ES policy clips its command. The
  critic is a separate tanh MLP on the same inputs ``[z, g z]``.
* :class:`GatedSACPolicy` (SAC): SAC squashes its Gaussian by tanh, so the mean is ``atanh(u)``
  (``u`` clipped to 1 - 1e-4 of the ends) and the deterministic action is ``u``. The two Q critics
  are SB3's ReLU MLPs on ``[z, g z, x0]`` and the action.

In both, the first ``actor_warmup`` gradient steps train the critics only: a taught actor is not
pushed around by critics that know nothing yet (the count is in the policy's state, so a resumed run
goes on from it).

SAC's actor can also be held near the MLP it started from (``anchor``): its loss gains
``anchor * mean(((u - u_start) / relative)^2)`` over the batch's observations, a behaviour-cloning
term toward the start as in TD3+BC (Fujimoto and Gu 2021), so that the critics' action-gradient
moves the actor only where it outweighs the pull. The start's weights are kept in the actor's state.

The observation statistics are fixed (those of the MLP the run starts from), so the runs train
without VecNormalize's observation statistics (``norm_obs=False``).

:func:`copy_es_weights` loads an :class:`~beam_agents.learned.es_policy.MLPParams` into either actor (the
DAgger student or a saved ES policy): before any update the SB3 policy's deterministic action is the ES
policy's, to float32 rounding. :func:`gated_policy_kwargs` builds the policy keywords from it.

Every keyword is a plain number or list, so SB3 saves ``policy_kwargs`` as JSON and the model zip
loads without unpickling anything; :mod:`beam_agents.files.safe_loading` accepts these classes (by module and
name) besides the algorithms' own.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from stable_baselines3.sac.policies import LOG_STD_MAX, LOG_STD_MIN, Actor, SACPolicy
from torch import nn

from beam_agents.learned.es_policy import GATE, OBS_CLIP, X0, MLPParams, layout_keywords

__all__ = ["GatedMlpPolicy", "GatedSACPolicy", "copy_es_weights", "gated_policy_kwargs"]


class GatedFeatures(BaseFeaturesExtractor):
    """``[z, g z, x0]``: the normalized observation, its products with theta_dot, the achieved x0."""

    def __init__(
        self, observation_space: spaces.Box, obs_mean: list[float], obs_std: list[float], x0_index: int = X0,
        gate_index: int = GATE,
    ) -> None:  # fmt: skip
        d = int(np.prod(observation_space.shape))
        for name, v in (("x0_index", x0_index), ("gate_index", gate_index)):
            if isinstance(v, bool) or not isinstance(v, int) or not 0 <= v < d:
                raise ValueError(f"{name} must be an observation entry, an integer in [0, {d}), got {v!r}")
        self.x0_index, self.gate_index = x0_index, gate_index
        if len(obs_mean) != d or len(obs_std) != d:
            raise ValueError(
                f"obs_mean and obs_std must have the observation's {d} entries, got {len(obs_mean)} and "
                f"{len(obs_std)}"
            )
        if not all(s > 0 for s in obs_std):
            raise ValueError("obs_std must be > 0")
        super().__init__(observation_space, features_dim=2 * d + 1)
        self.register_buffer("mean", torch.as_tensor(obs_mean, dtype=torch.float32))
        self.register_buffer("std", torch.as_tensor(obs_std, dtype=torch.float32))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        z = torch.clamp((obs - self.mean) / self.std, -OBS_CLIP, OBS_CLIP)
        g, x = self.gate_index, self.x0_index
        return torch.cat([z, obs[:, g : g + 1] * z, obs[:, x : x + 1]], dim=1)


class GatedExtractor(nn.Module):
    """The actor's hidden layer (its latent carries x0 as the last entry) and the critic's MLP."""

    def __init__(self, inputs: int, hidden: int, vf_arch: list[int]) -> None:
        super().__init__()
        self.pi = nn.Sequential(nn.Linear(inputs, hidden), nn.Tanh())
        layers: list[nn.Module] = []
        width = inputs
        for units in vf_arch:
            layers += [nn.Linear(width, units), nn.Tanh()]
            width = units
        self.vf = nn.Sequential(*layers)
        self.latent_dim_pi = hidden + 1
        self.latent_dim_vf = width

    def forward(self, features: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        return self.forward_actor(features), self.forward_critic(features)

    def forward_actor(self, features: torch.Tensor) -> torch.Tensor:
        return torch.cat([self.pi(features[:, :-1]), features[:, -1:]], dim=1)

    def forward_critic(self, features: torch.Tensor) -> torch.Tensor:
        return self.vf(features[:, :-1])


class RelativeHead(nn.Module):
    """``x0 + relative * tanh(w2 . h + b2)`` from the latent ``[h, x0]``."""

    def __init__(self, hidden: int, relative: float) -> None:
        super().__init__()
        self.out = nn.Linear(hidden, 1)
        self.relative = float(relative)

    def forward(self, latent: torch.Tensor) -> torch.Tensor:
        return latent[:, -1:] + self.relative * torch.tanh(self.out(latent[:, :-1]))


_OWN_LAYOUT = ("net_arch", "activation_fn", "features_extractor_class", "features_extractor_kwargs")


def _check_layout(
    cls: str, observation_space: spaces.Space, action_space: spaces.Space, relative: float, hidden: int,
    layers: Any, actor_warmup: int, kwargs: dict[str, Any],
) -> None:  # fmt: skip
    if not isinstance(action_space, spaces.Box) or action_space.shape != (1,):
        raise ValueError(f"{cls} needs a Box action of shape (1,), got {action_space}")
    if not isinstance(observation_space, spaces.Box) or len(observation_space.shape) != 1:
        raise ValueError(f"{cls} needs a flat Box observation, got {observation_space}")
    if not (0 < float(relative) <= 2):
        raise ValueError(f"relative must be in (0, 2], got {relative!r}")
    if int(hidden) < 1 or any(int(u) < 1 for u in layers):
        raise ValueError(f"hidden and the critic's layers must be positive, got {hidden!r} and {layers!r}")
    if int(actor_warmup) < 0:
        raise ValueError(f"actor_warmup must be >= 0, got {actor_warmup!r}")
    for key in _OWN_LAYOUT:
        if key in kwargs:
            raise ValueError(f"{cls} sets {key} itself (use hidden and the critic's layers)")


class GatedMlpPolicy(ActorCriticPolicy):
    """PPO's actor-critic with the ES policy's actor (see the module docstring).

    Parameters
    ----------
    observation_space, action_space, lr_schedule
        As for ``ActorCriticPolicy`` (a flat Box observation, a one-dimensional Box action).
    obs_mean, obs_std : list of float
        The observation statistics the actor normalizes with (fixed).
    relative : float
        The largest command offset from the achieved x0, in action units, in (0, 2].
    hidden : int
        The actor's hidden units.
    vf_arch : list of int
        The critic's hidden layers.
    log_std_init : float
        The initial log standard deviation of the action noise, in action units.
    actor_warmup : int
        Gradient steps at the start that update the critic only.
    x0_index, gate_index : int
        The observation's entries of the achieved x0 and of theta_dot (2 and 6; 3 and 7 on -v1:
        :func:`beam_agents.learned.es_policy.obs_layout`).
    **kwargs
        Passed to ``ActorCriticPolicy`` (optimizer settings); the network layout is this class's own.
    """

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        lr_schedule: Any,
        obs_mean: list[float],
        obs_std: list[float],
        relative: float,
        hidden: int = 128,
        vf_arch: list[int] | tuple[int, ...] = (64, 64),
        log_std_init: float = -5.0,
        actor_warmup: int = 0,
        x0_index: int = X0,
        gate_index: int = GATE,
        **kwargs: Any,
    ) -> None:
        _check_layout(
            type(self).__name__, observation_space, action_space, relative, hidden, vf_arch, actor_warmup,
            kwargs,
        )  # fmt: skip
        self.relative, self.hidden, self.vf_arch = float(relative), int(hidden), [int(u) for u in vf_arch]
        self.actor_warmup = int(actor_warmup)
        super().__init__(
            observation_space,
            action_space,
            lr_schedule,
            ortho_init=False,
            log_std_init=log_std_init,
            features_extractor_class=GatedFeatures,
            features_extractor_kwargs=_features_kwargs(obs_mean, obs_std, x0_index, gate_index),
            **kwargs,
        )

    def evaluate_actions(self, obs: Any, actions: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, Any]:
        """As ``ActorCriticPolicy``'s; in the first ``actor_warmup`` gradient steps only the values carry
        gradients (PPO's loss then trains the critic alone)."""
        if torch.is_grad_enabled() and int(self.warmup_left) > 0:
            self.warmup_left -= 1
            with torch.no_grad():
                _, log_prob, entropy = super().evaluate_actions(obs, actions)
            return self.predict_values(obs), log_prob, entropy
        return super().evaluate_actions(obs, actions)

    def _build_mlp_extractor(self) -> None:
        self.mlp_extractor = GatedExtractor(self.features_dim - 1, self.hidden, self.vf_arch)

    def _build(self, lr_schedule: Any) -> None:
        self._build_mlp_extractor()
        self.action_net = RelativeHead(self.hidden, self.relative)
        self.log_std = nn.Parameter(torch.full((1,), float(self.log_std_init)), requires_grad=True)
        self.value_net = nn.Linear(self.mlp_extractor.latent_dim_vf, 1)
        self.register_buffer("warmup_left", torch.tensor(self.actor_warmup, dtype=torch.long))
        self.optimizer = self.optimizer_class(self.parameters(), lr=lr_schedule(1), **self.optimizer_kwargs)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        for key in (*_OWN_LAYOUT, "ortho_init"):
            data.pop(key, None)
        fe = self.features_extractor
        data.update(
            obs_mean=fe.mean.tolist(), obs_std=fe.std.tolist(), relative=self.relative, hidden=self.hidden,
            vf_arch=self.vf_arch, actor_warmup=self.actor_warmup, **_layout_keywords(fe),
        )  # fmt: skip
        return data


class GatedActor(Actor):
    """SAC's actor with the ES policy's MLP as the mean (through atanh) and a state-independent std."""

    EDGE = 1e-4

    def __init__(
        self, *args: Any, hidden: int, relative: float, warmup: int, anchor: float = 0.0, **kwargs: Any
    ) -> None:  # fmt: skip
        super().__init__(*args, **kwargs)
        del self.mu, self.log_std  # SB3's linear heads: replaced by the MLP and one parameter
        self.hidden, self.relative, self.anchor = int(hidden), float(relative), float(anchor)
        self.pi = nn.Sequential(nn.Linear(self.features_dim - 1, self.hidden), nn.Tanh())
        self.out = nn.Linear(self.hidden, 1)
        self.log_std_param = nn.Parameter(torch.full((1,), float(self.log_std_init)))
        self.register_buffer("warmup_left", torch.tensor(int(warmup), dtype=torch.long))
        for name, value in self._mlp_weights().items():  # the start the anchor pulls toward
            self.register_buffer(f"start_{name}", value.detach().clone())
        self.anchor_obs: Any = None  # the observations of the last actor loss (set by action_log_prob)

    def _mlp_weights(self, start: bool = False) -> dict[str, torch.Tensor]:
        """The MLP's weights (``start``: those it started from, the anchor's buffers)."""
        if start:
            return {name: getattr(self, f"start_{name}") for name in ("w1", "b1", "w2", "b2")}
        layer = self.pi[0]
        return {"w1": layer.weight, "b1": layer.bias, "w2": self.out.weight, "b2": self.out.bias}

    def keep_start(self) -> None:
        """Make the actor's present weights the start that ``anchor`` pulls toward."""
        with torch.no_grad():
            for name, value in self._mlp_weights().items():
                getattr(self, f"start_{name}").copy_(value)

    def command(self, obs: Any, start: bool = False) -> torch.Tensor:
        """``u``, the ES policy's command (before SB3's clip to the action bounds); ``start``: the
        command of the weights the actor started from."""
        f = self.extract_features(obs, self.features_extractor)
        w = self._mlp_weights(start)
        h = torch.tanh(nn.functional.linear(f[:, :-1], w["w1"], w["b1"]))
        return f[:, -1:] + self.relative * torch.tanh(nn.functional.linear(h, w["w2"], w["b2"]))

    def anchor_loss(self) -> torch.Tensor:
        """``anchor * mean(((u - u_start) / relative)^2)`` on the last actor loss's observations."""
        with torch.no_grad():
            target = self.command(self.anchor_obs, start=True)
        return self.anchor * torch.mean(((self.command(self.anchor_obs) - target) / self.relative) ** 2)

    def get_action_dist_params(self, obs: Any) -> tuple[torch.Tensor, torch.Tensor, dict[str, torch.Tensor]]:
        u = torch.clamp(self.command(obs), -1 + self.EDGE, 1 - self.EDGE)
        log_std = torch.clamp(self.log_std_param, LOG_STD_MIN, LOG_STD_MAX).expand_as(u)
        return torch.atanh(u), log_std, {}

    def action_log_prob(self, obs: Any) -> tuple[torch.Tensor, torch.Tensor]:
        if torch.is_grad_enabled() and int(self.warmup_left) > 0:  # the actor's loss: critics only, yet
            self.warmup_left -= 1
            with torch.no_grad():
                mean, log_std, _ = self.get_action_dist_params(obs)
            return self.action_dist.log_prob_from_params(mean, log_std)
        if torch.is_grad_enabled() and self.anchor > 0:  # SAC's actor loss: its optimizer adds the anchor
            self.anchor_obs = obs
        return super().action_log_prob(obs)


class _ScaledAdam(torch.optim.Adam):
    """Adam whose steps use ``scale`` times the learning rate its param groups hold and, for an actor
    with an ``anchor``, add the gradient of its :meth:`GatedActor.anchor_loss` to the loss's."""

    def __init__(self, params: Any, scale: float, actor: GatedActor | None = None, **kwargs: Any) -> None:
        super().__init__(params, **kwargs)
        self.scale = float(scale)
        self.actor = [actor] if actor is not None else []  # a list: not a submodule, not in state_dict

    @torch.no_grad()
    def step(self, closure: Any = None) -> Any:
        for actor in self.actor:
            if actor.anchor_obs is not None:
                with torch.enable_grad():
                    actor.anchor_loss().backward()
                actor.anchor_obs = None
        held = [group["lr"] for group in self.param_groups]
        for group in self.param_groups:
            group["lr"] = group["lr"] * self.scale
        try:
            return super().step(closure)
        finally:
            for group, lr in zip(self.param_groups, held, strict=True):
                group["lr"] = lr


class GatedSACPolicy(SACPolicy):
    """SAC's policy with the ES policy's actor (see the module docstring).

    Parameters
    ----------
    observation_space, action_space, lr_schedule
        As for ``SACPolicy`` (a flat Box observation, a one-dimensional Box action).
    obs_mean, obs_std : list of float
        The observation statistics the actor normalizes with (fixed).
    relative : float
        The largest command offset from the achieved x0, in action units, in (0, 2].
    hidden : int
        The actor's hidden units.
    qf_arch : list of int
        The Q critics' hidden layers (ReLU).
    log_std_init : float
        The initial log standard deviation of the Gaussian before tanh (near x0 = 0, of the action).
    actor_warmup : int
        Gradient steps at the start that update the critics (and the entropy coefficient) only.
    actor_lr_scale : float
        The actor's learning rate as a fraction of the critics' (SAC has one ``learning_rate``).
    anchor : float
        The weight (>= 0) of the actor's pull toward the MLP it started from (see the module
        docstring); 0 turns it off.
    x0_index, gate_index : int
        The observation's entries of the achieved x0 and of theta_dot (2 and 6; 3 and 7 on -v1:
        :func:`beam_agents.learned.es_policy.obs_layout`).
    **kwargs
        Passed to ``SACPolicy`` (optimizer settings, ``n_critics``).
    """

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Box,
        lr_schedule: Any,
        obs_mean: list[float],
        obs_std: list[float],
        relative: float,
        hidden: int = 128,
        qf_arch: list[int] | tuple[int, ...] = (256, 256),
        log_std_init: float = -5.0,
        actor_warmup: int = 0,
        actor_lr_scale: float = 1.0,
        anchor: float = 0.0,
        x0_index: int = X0,
        gate_index: int = GATE,
        **kwargs: Any,
    ) -> None:
        _check_layout(
            type(self).__name__, observation_space, action_space, relative, hidden, qf_arch, actor_warmup,
            kwargs,
        )  # fmt: skip
        if not (0 < float(actor_lr_scale) <= 1):
            raise ValueError(f"actor_lr_scale must be in (0, 1], got {actor_lr_scale!r}")
        if not (float(anchor) >= 0 and np.isfinite(float(anchor))):
            raise ValueError(f"anchor must be a finite number >= 0, got {anchor!r}")
        self.relative, self.hidden, self.qf_arch = float(relative), int(hidden), [int(u) for u in qf_arch]
        self.actor_warmup, self.actor_lr_scale = int(actor_warmup), float(actor_lr_scale)
        self.anchor = float(anchor)
        super().__init__(
            observation_space,
            action_space,
            lr_schedule,
            net_arch={"pi": [], "qf": self.qf_arch},
            log_std_init=log_std_init,
            features_extractor_class=GatedFeatures,
            features_extractor_kwargs=_features_kwargs(obs_mean, obs_std, x0_index, gate_index),
            **kwargs,
        )

    def _build(self, lr_schedule: Any) -> None:
        super()._build(lr_schedule)
        if self.actor_lr_scale != 1.0 or self.anchor > 0:  # the same Adam, its steps scaled (SAC resets
            self.actor.optimizer = _ScaledAdam(  # the lr every update) and the anchor's gradient added
                self.actor.parameters(), self.actor_lr_scale, actor=self.actor, lr=lr_schedule(1),
                **self.optimizer_kwargs,
            )  # fmt: skip

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        for key in (*_OWN_LAYOUT, "use_sde", "use_expln", "clip_mean"):
            data.pop(key, None)
        fe = self.actor.features_extractor
        data.update(
            obs_mean=fe.mean.tolist(), obs_std=fe.std.tolist(), relative=self.relative, hidden=self.hidden,
            qf_arch=self.qf_arch, actor_warmup=self.actor_warmup, actor_lr_scale=self.actor_lr_scale,
            anchor=self.anchor, **_layout_keywords(fe),
        )  # fmt: skip
        return data

    def make_actor(self, features_extractor: BaseFeaturesExtractor | None = None) -> GatedActor:
        actor_kwargs = self._update_features_extractor(self.actor_kwargs, features_extractor)
        return GatedActor(
            **actor_kwargs, hidden=self.hidden, relative=self.relative, warmup=self.actor_warmup,
            anchor=self.anchor,
        ).to(self.device)  # fmt: skip


def _features_kwargs(
    obs_mean: list[float], obs_std: list[float], x0_index: int, gate_index: int
) -> dict[str, Any]:
    return {"obs_mean": list(obs_mean), "obs_std": list(obs_std), **layout_keywords(x0_index, gate_index)}


def _layout_keywords(fe: GatedFeatures) -> dict[str, int]:
    """The features' observation layout as saved keywords
    (:func:`beam_agents.learned.es_policy.layout_keywords`)."""
    return layout_keywords(fe.x0_index, fe.gate_index)


def gated_policy_kwargs(params: MLPParams, **extra: Any) -> dict[str, Any]:
    """The :class:`GatedMlpPolicy` keywords of an ES policy's MLP (its statistics, size, relative and,
    where they are not the -v0 observation's, its x0 and theta_dot entries), with ``extra``
    (``vf_arch``, ``log_std_init``) added; plain numbers and lists only."""
    return {
        "obs_mean": [float(v) for v in params.mean],
        "obs_std": [float(v) for v in params.std],
        "relative": float(params.relative),
        "hidden": int(params.hidden),
        **extra,
        **layout_keywords(params.x0_index, params.gate_index),
    }


def copy_es_weights(policy: GatedMlpPolicy | GatedSACPolicy, params: MLPParams) -> None:
    """Set the actor of ``policy`` to the MLP ``params`` (its statistics must be the policy's).

    Raises
    ------
    ValueError
        The sizes, statistics or ``relative`` differ.
    """
    if isinstance(policy, GatedSACPolicy):
        fe, layer, out = policy.actor.features_extractor, policy.actor.pi[0], policy.actor.out
    else:
        fe, layer, out = policy.features_extractor, policy.mlp_extractor.pi[0], policy.action_net.out
    if params.hidden != policy.hidden or params.obs_size != fe.mean.numel():
        raise ValueError(
            f"the MLP has {params.obs_size} inputs and {params.hidden} hidden units, the policy "
            f"{fe.mean.numel()} and {policy.hidden}"
        )
    same = np.allclose(fe.mean.numpy(), params.mean, rtol=1e-6)
    same = same and np.allclose(fe.std.numpy(), params.std, rtol=1e-6)
    if not same or abs(params.relative - policy.relative) > 1e-12:
        raise ValueError("the MLP's observation statistics or relative differ from the policy's")
    if (params.x0_index, params.gate_index) != (fe.x0_index, fe.gate_index):
        raise ValueError(
            f"the MLP reads x0 and theta_dot at entries {(params.x0_index, params.gate_index)}, the policy "
            f"at {(fe.x0_index, fe.gate_index)}"
        )
    with torch.no_grad():
        layer.weight.copy_(torch.as_tensor(params.w1.T, dtype=torch.float32))
        layer.bias.copy_(torch.as_tensor(params.b1, dtype=torch.float32))
        out.weight.copy_(torch.as_tensor(params.w2[None, :], dtype=torch.float32))
        out.bias.fill_(float(params.b2))
    if isinstance(policy, GatedSACPolicy):
        policy.actor.keep_start()
