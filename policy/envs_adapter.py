"""Everything this package needs from robosuite_envs and qp_filter, in one place.

Each accessor raises `Unavailable` with a one-line reason when the dependency (or the piece
of it) is missing, so callers can say clearly which stage cannot run instead of skipping it.
- `make_env(task, seed)`: the lab task (robosuite_envs.catalog.make), seeded, with the
  chemistry layer on;
- `make_expert(task, env)`: the task's scripted expert (robosuite_envs.catalog.make_expert);
- `abstraction_for(env)`: low-level action -> SemanticAction (the env's one-step-ahead
  semantic abstraction) and back (`policy.guard.scale_realize`);
- `motion_available()`: whether qp_filter's robosuite integration (the torque-level CBF-QP,
  installed per episode by `policy.motion`) is there.
"""

from __future__ import annotations

import importlib
import pkgutil
from typing import Any

import numpy as np

from policy.abstraction import LabEnvAbstraction, upright_action
from policy.guard import scale_realize
from robosuite_envs.semantic import command_plate

_ENV_CACHE: dict[str, Any] = {}
_CUSTOM_ENVS: dict[str, Any] = {}
_CUSTOM_EXPERTS: dict[str, Any] = {}


def register_env(task: str, factory: Any, expert: Any = None) -> None:
    """Register a custom env factory `(task_seed=...) -> env` (and expert `(env) -> expert`)
    under a task name; it takes precedence over robosuite_envs (tests, other stacks)."""
    _CUSTOM_ENVS[task] = factory
    _ENV_CACHE.pop(task, None)
    if expert is not None:
        _CUSTOM_EXPERTS[task] = expert


class Unavailable(RuntimeError):
    """A dependency this stage needs is not there (message: which and why)."""


def _import(name: str) -> Any:
    try:
        return importlib.import_module(name)
    except ImportError as e:
        raise Unavailable(f"{name} is not importable ({e})") from None


def _catalog() -> Any:
    _import("robosuite_envs")
    try:
        return importlib.import_module("robosuite_envs.catalog")
    except ImportError:
        return None


def task_class(task: str) -> type:
    pkg = _import("robosuite_envs.tasks")
    if hasattr(pkg, "TASKS") and task in pkg.TASKS:
        return pkg.TASKS[task]
    for mod in pkgutil.iter_modules(pkg.__path__):
        m = importlib.import_module(f"robosuite_envs.tasks.{mod.name}")
        cls = getattr(m, task, None)
        if isinstance(cls, type):
            return cls
    raise Unavailable(f"robosuite_envs has no task {task!r}")


def available_tasks() -> list[str]:
    """Tasks whose module imports (implemented), in catalog order."""
    cat = _catalog()
    if cat is not None:
        out = []
        for name in cat.TASKS:
            try:
                cat.load_task_class(name)
            except (ImportError, AttributeError):
                continue
            out.append(name)
        return out
    pkg = _import("robosuite_envs.tasks")
    if hasattr(pkg, "TASKS"):
        return sorted(pkg.TASKS)
    out = []
    base = getattr(importlib.import_module("robosuite_envs.tasks.base"), "LabEnv", None)
    for mod in pkgutil.iter_modules(pkg.__path__):
        m = importlib.import_module(f"robosuite_envs.tasks.{mod.name}")
        for k, v in vars(m).items():
            if isinstance(v, type) and base is not None and issubclass(v, base) and v is not base \
                    and v.__module__ == m.__name__:
                out.append(k)
    return sorted(set(out))


def make_env(task: str, seed: int, reuse: bool = True) -> Any:
    """The task env, reset-ready. Reused per process (creation costs seconds); re-seeded."""
    env = _ENV_CACHE.get(task) if reuse else None
    if env is None:
        rs = _import("robosuite_envs") if task not in _CUSTOM_ENVS else None
        if task in _CUSTOM_ENVS:
            env = _CUSTOM_ENVS[task](task_seed=seed)
        else:
            cat = _catalog()
            if cat is not None:
                if task not in cat.TASKS:
                    raise Unavailable(f"robosuite_envs has no task {task!r}; known: {', '.join(cat.TASKS)}")
                try:
                    env = cat.make(task, task_seed=seed)
                except ImportError as e:
                    raise Unavailable(f"task {task!r} is not implemented yet ({e})") from None
            else:
                env = task_class(task)(task_seed=seed)
        if reuse:
            _ENV_CACHE[task] = env
    seed_fn = getattr(type(env), "seed", None)  # robosuite may shadow the method with an attribute
    if callable(seed_fn):
        seed_fn(env, seed)
    return env


def make_expert(task: str, env: Any) -> Any:
    """The scripted expert for the task: `robosuite_envs.experts.expert_for(task, env)` if
    the envs package has one, else the `*Expert` class whose module names the task family."""
    if task in _CUSTOM_EXPERTS:
        return _CUSTOM_EXPERTS[task](env)
    cat = _catalog()
    if cat is not None and hasattr(cat, "make_expert"):
        try:
            return cat.make_expert(task, env)
        except (ImportError, AttributeError, KeyError) as e:
            raise Unavailable(f"no scripted expert for {task!r} yet ({e})") from None
    ex = _import("robosuite_envs.experts")
    if hasattr(ex, "expert_for"):
        return ex.expert_for(task, env)
    if hasattr(ex, "EXPERTS") and task in ex.EXPERTS:
        return ex.EXPERTS[task](env)
    raise Unavailable(f"robosuite_envs.experts has no expert registry for {task!r}")


class EnvAbstraction:
    """Adapter over the env's semantic abstraction: `env.semantic_action(action)`."""

    def __init__(self, fn_name: str) -> None:
        self.fn_name = fn_name

    def abstract(self, action: np.ndarray, env: Any, state: Any) -> Any:
        return getattr(env, self.fn_name)(np.asarray(action, dtype=np.float64))

    def abstract_all(self, action: np.ndarray, env: Any, state: Any) -> list[Any]:
        """Every semantic action of the step: the env's `semantic_actions` when it has it
        (robosuite lab envs: e.g. `place` and the `heat` a hot plate implies), else the one."""
        many = getattr(env, "semantic_actions", None)
        if callable(many):
            return list(many(np.asarray(action, dtype=np.float64)))
        one = self.abstract(action, env, state)
        return [] if one is None else [one]

    def realize_device(self, repaired: Any, proposed: Any, env: Any) -> str:
        """A repaired heat on the hot plate: the plate's setpoint set to the repaired target
        (`robosuite_envs.semantic.command_plate`); raises when the env has no such plate."""
        return command_plate(env, float(repaired.target_temperature_c))

    def upright(self, action: np.ndarray, env: Any) -> np.ndarray | None:
        """The env's own `upright_action(action)` if it has one, else
        `policy.abstraction.upright_action` (robosuite lab envs: the held container righted)."""
        if callable(getattr(env, "upright_action", None)):
            return env.upright_action(np.asarray(action, dtype=np.float64))
        return upright_action(action, env)

    def realize(self, repaired: Any, proposed: Any, action: np.ndarray, env: Any) -> np.ndarray:
        """The env's own `realize_action(repaired, proposed, action)` if it has one, else
        `policy.guard.scale_realize` (OSC delta-pose layout)."""
        if callable(getattr(env, "realize_action", None)):
            return env.realize_action(repaired, proposed, np.asarray(action, dtype=np.float64))
        return scale_realize(repaired, proposed, action)


ABSTRACTION_NAMES = ("semantic_action", "abstract_action")


def abstraction_for(env: Any) -> Any:
    """The env's own abstraction if it has one, else `policy.abstraction.LabEnvAbstraction`
    for robosuite lab envs (those with a chemistry layer)."""
    for name in ABSTRACTION_NAMES:
        if callable(getattr(env, name, None)):
            return EnvAbstraction(name)
    if getattr(env, "layer", None) is not None and hasattr(env, "sim"):
        return LabEnvAbstraction()
    raise Unavailable(f"{type(env).__name__} has no semantic abstraction ({' / '.join(ABSTRACTION_NAMES)})")


def motion_available() -> tuple[bool, str]:
    """(whether the torque-level CBF-QP filter can be installed on robosuite envs, why not)."""
    try:
        from qp_filter.robosuite_wrapper import SafeRobosuiteEnv  # noqa: F401  # lazy: scipy; this is the probe
    except ImportError as e:
        return False, f"qp_filter.robosuite_wrapper unavailable ({e})"
    return True, ""
