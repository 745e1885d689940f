"""The thesis's motor-control tasks as Gymnasium environments.

Importing this package registers the nine task ids (Lawrence 2009, chapter 3):
``Cannon0-v0``, ``Cannon1-v0``, ``Dart0-v0`` .. ``Dart2-v0`` and
``Quadruped0-v0`` .. ``Quadruped3-v0``. Every environment class takes a
``variant`` keyword that selects the noise and sensor set of the id.
"""

from gymnasium.envs.registration import register, registry

__all__ = ["TASK_IDS"]

_TASKS = {
    **{f"Cannon{v}-v0": ("envs.cannon:CannonEnv", v) for v in range(2)},
    **{f"Dart{v}-v0": ("envs.dart:DartEnv", v) for v in range(3)},
    **{f"Quadruped{v}-v0": ("envs.quadruped:QuadrupedEnv", v) for v in range(4)},
}

TASK_IDS: tuple[str, ...] = tuple(_TASKS)

for _env_id, (_entry_point, _variant) in _TASKS.items():
    if _env_id not in registry:
        register(id=_env_id, entry_point=_entry_point, kwargs={"variant": _variant})
