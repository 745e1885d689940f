"""Policies with episodic Gaussian exploration in parameter space.

A policy is a deterministic controller ``u = g(obs; theta)`` whose parameter
vector theta is what the algorithms explore and learn (thesis section 2.2.4):
each trial (or each decision) runs with a ~ N(theta, Sigma_e), Sigma_e diagonal
with standard deviations ``exploration_std``. The eligibility of a draw is
Sigma_e^-1 (a - theta) and its covariance Sigma_e^-1.

- :class:`ConstantPolicy`: the controller's output is theta itself; the
  thesis's open-loop tasks, where the action is the trial's plan.
- :class:`LinearPolicy`: u = W obs (+ b), as in ARS.
- :class:`MlpPolicy`: a small tanh MLP whose weights are theta, as in PGPE/ARS.
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.preprocessing import get_action_dim, get_flattened_obs_dim
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from torch import nn
from torch.func import functional_call, vmap

__all__ = ["ConstantPolicy", "EpisodicPolicy", "LinearPolicy", "MlpPolicy"]


class _ConstantController(nn.Module):
    """u = theta: the parameters are the plan itself, whatever the observation."""

    def __init__(self, action_dim: int):
        super().__init__()
        self.plan = nn.Parameter(th.zeros(action_dim, dtype=th.float64))

    def forward(self, obs: th.Tensor) -> th.Tensor:
        return self.plan.expand(*obs.shape[:-1], -1)


class EpisodicPolicy(BasePolicy):
    """Deterministic controller with Gaussian exploration over its flattened parameter vector.

    ``predict(obs, deterministic=True)`` is the controller at theta. ``predict(obs, deterministic=False)`` draws a
    fresh parameter vector theta + epsilon for every call and every observation row (from torch's generator, not
    the algorithm's exploration generator), whereas training holds one draw for a whole trial (``resample="trial"``):
    a stochastic rollout through ``predict`` is not a training trial.

    :param observation_space: observation space of the environment
    :param action_space: action space (a ``Box``)
    :param lr_schedule: learning-rate schedule (the optimizer is built with its initial value)
    :param exploration_std: the diagonal of Sigma_e^(1/2): a float or one value per parameter
    :param initial_mean: initial parameter vector theta (default: the controller's own initialisation;
        for :class:`ConstantPolicy` the centre of a bounded action box, else zeros)
    :param net_arch: hidden layer sizes of the controller (``[]`` is linear)
    :param activation_fn: activation between hidden layers
    :param with_bias: whether the controller's layers have biases
    :param squash_output: squash the output with tanh into the action box (else actions are clipped)
    :param optimizer_class: optimizer that applies the algorithm's ascent steps
    :param optimizer_kwargs: extra optimizer arguments
    """

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        lr_schedule: Schedule,
        exploration_std: float | np.ndarray | list[float] = 1.0,
        initial_mean: np.ndarray | list[float] | None = None,
        net_arch: list[int] | None = None,
        activation_fn: type[nn.Module] = nn.Tanh,
        with_bias: bool = True,
        squash_output: bool = False,
        optimizer_class: type[th.optim.Optimizer] = th.optim.SGD,
        optimizer_kwargs: dict[str, Any] | None = None,
    ):
        if not isinstance(action_space, spaces.Box):
            raise ValueError(f"action_space: episodic policies need a Box action space, got {action_space}")
        super().__init__(
            observation_space,
            action_space,
            optimizer_class=optimizer_class,
            optimizer_kwargs=optimizer_kwargs,
            squash_output=squash_output,
        )
        self.net_arch = [] if net_arch is None else list(net_arch)
        self.activation_fn = activation_fn
        self.with_bias = with_bias
        self.controller = self._make_controller().to(th.float64)
        # (weight[, bias] slices of theta, activation) per layer of a plain Linear / Tanh / ReLU stack, for a
        # NumPy forward pass without torch's per-call dispatch; None: the torch path
        self._numpy_layers = _numpy_stack(self.controller)
        self._param_shapes = {name: p.shape for name, p in self.controller.named_parameters()}
        self.n_params = sum(p.numel() for p in self.controller.parameters())
        if initial_mean is not None:
            self.set_mean(self._as_param_vector("initial_mean", initial_mean))
        elif isinstance(self.controller, _ConstantController):
            self.set_mean(self._default_plan())
        std = self._as_param_vector("exploration_std", exploration_std)
        if np.any(std <= 0):
            raise ValueError(f"exploration_std must be > 0 for every parameter, got {exploration_std}")
        self.log_std = nn.Parameter(th.as_tensor(np.log(std), dtype=th.float64), requires_grad=False)
        self._initial_mean = None if initial_mean is None else np.asarray(initial_mean, dtype=np.float64).tolist()
        self._exploration_std_arg = np.asarray(exploration_std, dtype=np.float64).tolist()
        # as in SB3: type[Optimizer] does not know the subclasses' lr argument
        params, lr = self.controller.parameters(), lr_schedule(1)
        self.optimizer = self.optimizer_class(params, lr=lr, **self.optimizer_kwargs)  # type: ignore[call-arg]

    # --- construction -----------------------------------------------------------------------

    def _make_controller(self) -> nn.Module:
        action_dim = get_action_dim(self.action_space)
        sizes = [get_flattened_obs_dim(self.observation_space), *self.net_arch]
        layers: list[nn.Module] = []
        for fan_in, fan_out in itertools.pairwise(sizes):
            layers += [nn.Linear(fan_in, fan_out, bias=self.with_bias), self.activation_fn()]
        head = nn.Linear(sizes[-1], action_dim, bias=self.with_bias)
        layers.append(head)
        if not self.net_arch:  # a linear controller starts at zero, as in ARS
            nn.init.zeros_(head.weight)
        return nn.Sequential(nn.Flatten(), *layers)

    def _default_plan(self) -> np.ndarray:
        low, high = self.action_space.low.astype(np.float64), self.action_space.high.astype(np.float64)  # type: ignore[attr-defined]
        bounded = np.isfinite(low) & np.isfinite(high)
        return np.where(bounded, (low + high) / 2, 0.0)

    def _as_param_vector(self, name: str, value: Any) -> np.ndarray:
        array = np.asarray(value, dtype=np.float64)
        # only a scalar is broadcast: a list of one entry for a longer vector is a mistake, not a shorthand
        array = np.full(self.n_params, array.item()) if array.ndim == 0 else array.reshape(-1)
        if array.shape != (self.n_params,):
            raise ValueError(
                f"{name} must be a float or have {self.n_params} entries (one per parameter), got {array.size}: {value!r}"
            )
        if not np.isfinite(array).all():
            raise ValueError(f"{name} must be finite, got {value}")
        return array

    def _get_constructor_parameters(self) -> dict[str, Any]:
        return dict(
            observation_space=self.observation_space,
            action_space=self.action_space,
            lr_schedule=self._dummy_schedule,  # the optimizer state is not part of a policy file
            exploration_std=self._exploration_std_arg,
            initial_mean=self._initial_mean,
            net_arch=self.net_arch,
            activation_fn=self.activation_fn,
            with_bias=self.with_bias,
            squash_output=self.squash_output,
            optimizer_class=self.optimizer_class,
            optimizer_kwargs=self.optimizer_kwargs,
        )

    # --- the parameter vector and its exploration ---------------------------------------------

    @property
    def mean(self) -> np.ndarray:
        """theta: the current parameter vector (a copy), float64."""
        return nn.utils.parameters_to_vector(self.controller.parameters()).detach().cpu().numpy().copy()

    def set_mean(self, theta: np.ndarray) -> None:
        """Copy ``theta`` into the controller's parameters (``th.tensor`` copies: never the caller's memory)."""
        theta = np.asarray(theta, dtype=np.float64).reshape(-1)
        if theta.size != self.n_params:
            raise ValueError(f"theta must have {self.n_params} entries, got {theta.size}")
        nn.utils.vector_to_parameters(th.tensor(theta, device=self.device), self.controller.parameters())

    @property
    def exploration_std(self) -> np.ndarray:
        """The diagonal of Sigma_e^(1/2), float64."""
        return np.exp(self.log_std.detach().cpu().numpy())

    def set_exploration_std(self, std: np.ndarray) -> None:
        std = self._as_param_vector("exploration_std", std)
        if np.any(std <= 0):
            raise ValueError("exploration_std must stay > 0")
        with th.no_grad():
            self.log_std.copy_(th.as_tensor(np.log(std)))

    def eligibility_cov(self) -> np.ndarray:
        """Var[psi] = Sigma_e^-1 for Gaussian exploration, (d, d)."""
        return np.diag(self.exploration_std**-2)

    # --- acting ------------------------------------------------------------------------------

    def perturbed_actions(self, obs: np.ndarray, thetas: np.ndarray) -> np.ndarray:
        """Actions of each sub-environment under its own parameter draw: obs (k, ...), thetas (k, d)."""
        layers = self._numpy_layers
        if layers is not None:  # the same arithmetic in NumPy: no torch dispatch on every environment step
            thetas = np.asarray(thetas, dtype=np.float64)
            out = np.asarray(obs, dtype=np.float64).reshape(len(thetas), -1)
            for weight_at, bias_at, activation in layers:
                weight = thetas[:, weight_at].reshape(len(thetas), -1, out.shape[1])
                out = np.einsum("koi,ki->ko", weight, out)
                if bias_at is not None:
                    out += thetas[:, bias_at]
                if activation is not None:
                    out = activation(out)
            return self._to_env_action(out)
        params = self._unflatten(th.as_tensor(thetas, dtype=th.float64, device=self.device))
        obs_t = th.as_tensor(np.asarray(obs), dtype=th.float64, device=self.device)
        with th.no_grad():
            out = vmap(lambda p, o: functional_call(self.controller, p, (o[None],))[0])(params, obs_t)
        return self._to_env_action(out.cpu().numpy())

    def _unflatten(self, thetas: th.Tensor) -> dict[str, th.Tensor]:
        params, start = {}, 0
        for name, shape in self._param_shapes.items():
            size = int(np.prod(shape))
            params[name] = thetas[:, start : start + size].reshape(-1, *shape)
            start += size
        return params

    def _to_env_action(self, raw: np.ndarray) -> np.ndarray:
        if self.squash_output:
            return self.unscale_action(np.tanh(raw))
        return raw

    def forward(self, obs: th.Tensor, deterministic: bool = True) -> th.Tensor:
        return self._predict(obs, deterministic)

    def _predict(self, observation: PyTorchObs, deterministic: bool = True) -> th.Tensor:
        obs = th.as_tensor(observation, dtype=th.float64)
        if deterministic:
            raw = self.controller(obs)
        else:  # one fresh parameter draw per observation row
            noise = th.randn(obs.shape[0], self.n_params, dtype=th.float64) * th.exp(self.log_std)
            thetas = th.as_tensor(self.mean, dtype=th.float64) + noise
            raw = vmap(lambda p, o: functional_call(self.controller, p, (o[None],))[0])(self._unflatten(thetas), obs)
        raw = raw.detach()
        return th.tanh(raw) if self.squash_output else raw


def _relu(x: np.ndarray) -> np.ndarray:
    return np.maximum(x, 0.0)


_NUMPY_ACTIVATIONS: dict[type[nn.Module], Any] = {nn.Tanh: np.tanh, nn.ReLU: _relu}


def _numpy_stack(controller: nn.Module) -> list[tuple[slice, slice | None, Any]] | None:
    """(weight slice, bias slice or None, NumPy activation or None) of theta per Linear layer of a Sequential of
    Flatten, Linear, Tanh and ReLU modules; None for any other controller."""
    if not isinstance(controller, nn.Sequential):
        return None
    layers: list[tuple[slice, slice | None, Any]] = []
    start = 0
    for module in controller:
        if isinstance(module, nn.Flatten):
            continue
        if isinstance(module, nn.Linear):
            weight_at = slice(start, start + module.weight.numel())
            start = weight_at.stop
            bias_at = None
            if module.bias is not None:
                bias_at = slice(start, start + module.bias.numel())
                start = bias_at.stop
            layers.append((weight_at, bias_at, None))
        elif type(module) in _NUMPY_ACTIVATIONS and layers and layers[-1][2] is None:
            layers[-1] = (*layers[-1][:2], _NUMPY_ACTIVATIONS[type(module)])
        else:
            return None
    return layers


class ConstantPolicy(EpisodicPolicy):
    """Open-loop plan: the action is the parameter vector itself (the observation is ignored).

    :param initial_mean: the initial plan; default the centre of the action box (zeros where unbounded)
    """

    def __init__(self, observation_space: spaces.Space, action_space: spaces.Space, lr_schedule: Schedule, **kwargs: Any):
        kwargs.pop("net_arch", None)
        super().__init__(observation_space, action_space, lr_schedule, **kwargs)

    def _make_controller(self) -> nn.Module:
        return _ConstantController(get_action_dim(self.action_space))

    def perturbed_actions(self, obs: np.ndarray, thetas: np.ndarray) -> np.ndarray:
        return self._to_env_action(np.array(thetas, dtype=np.float64))


class LinearPolicy(EpisodicPolicy):
    """u = W obs (+ b), the weights starting at zero (ARS's linear policy)."""

    def __init__(self, observation_space: spaces.Space, action_space: spaces.Space, lr_schedule: Schedule, **kwargs: Any):
        kwargs["net_arch"] = []
        kwargs.setdefault("with_bias", False)
        super().__init__(observation_space, action_space, lr_schedule, **kwargs)


class MlpPolicy(EpisodicPolicy):
    """A tanh MLP controller (default two hidden layers of 16) whose weights are explored."""

    def __init__(self, observation_space: spaces.Space, action_space: spaces.Space, lr_schedule: Schedule, **kwargs: Any):
        if kwargs.get("net_arch") is None:
            kwargs["net_arch"] = [16, 16]
        super().__init__(observation_space, action_space, lr_schedule, **kwargs)
