"""The Gymnasium environment :class:`PathFollowingEnv` on the Rust core."""

from __future__ import annotations

import os
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
import numpy.typing as npt
from gymnasium import spaces

from . import _core, _seeding
from ._core import ActionError, ConfigError

OPTION_KEYS = ("start", "velocity", "current", "max_steps")
RENDER_MODES = ["rgb_array"]

Array = npt.NDArray[np.float64]
Info = dict[str, Any]


def core_env_args(vessel: str, path: str, observation: str, current: Any,
                  current_speed: SupportsFloat, current_direction: SupportsFloat,
                  ) -> tuple[str, str, str, str, float, float]:
    """Normalises the keyword form's ``current`` (a mode name or a (speed, direction)
    pair, m/s and rad) to (mode, speed, direction)."""
    if isinstance(current, str):
        return vessel, path, observation, current, float(current_speed), float(current_direction)
    try:
        speed, direction = current
    except (TypeError, ValueError):
        raise ConfigError(
            f"current = {current!r} is not allowed; expected \"none\", \"random\", "
            "\"fixed\" or a (speed m/s, direction rad) pair"
        ) from None
    return vessel, path, observation, "fixed", float(speed), float(direction)


def read_config(config: str | os.PathLike[str]) -> str:
    """The text of a TOML configuration file (errors become :class:`ConfigError`)."""
    try:
        with open(config, encoding="utf-8") as f:
            return f.read()
    except OSError as e:
        raise ConfigError(f"config = {os.fspath(config)!r}: {e.strerror}") from e


def build_core(vessel: str, path: str, observation: str, current: Any,
               current_speed: SupportsFloat, current_direction: SupportsFloat,
               config: str | os.PathLike[str] | None, max_steps: int | None) -> _core.Env:
    """The Rust environment of the keyword form or of a TOML file."""
    if config is not None:
        # The keyword form's settings are the file's when config is given: refused, not
        # ignored.
        given = [name for name, value, default in (
            ("vessel", vessel, "mariner"), ("path", path, "straight"),
            ("observation", observation, "minimal"), ("current", current, "none"),
            ("current_speed", current_speed, 0.0), ("current_direction", current_direction, 0.0),
        ) if not (type(value) in (str, int, float) and value == default)]
        if max_steps is not None:
            given.append("max_steps")
        if given:
            raise ConfigError(f"{', '.join(given)}: set in the TOML file when config is given")
        text = read_config(config)
        return _core.Env.from_toml(text)
    args = core_env_args(vessel, path, observation, current, current_speed, current_direction)
    return _core.Env.from_keywords(*args, max_steps=max_steps)


def episode_options(options: dict[str, Any] | None) -> dict[str, Any]:
    """Checks ``reset(options=...)``: ``start`` = (north m, east m, ψ rad), ``velocity`` =
    (u, v, r), ``current`` = (speed m/s, direction rad), ``max_steps``."""
    if not options:
        return {}
    unknown = sorted(set(options) - set(OPTION_KEYS))
    if unknown:
        raise ConfigError(f"options {unknown} are not allowed; expected keys among {list(OPTION_KEYS)}")
    out: dict[str, Any] = {}
    for key, n in (("start", 3), ("velocity", 3), ("current", 2)):
        if options.get(key) is not None:
            values = tuple(float(v) for v in options[key])
            if len(values) != n:
                raise ConfigError(f"options[{key!r}] has {len(values)} values, expected {n}")
            out[key] = values
    if options.get("max_steps") is not None:
        n = options["max_steps"]
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ConfigError(f"options['max_steps'] = {n!r} is out of range; expected an integer ≥ 1")
        out["max_steps"] = int(n)
    return out


def box(low: Array, high: Array) -> spaces.Box:
    return spaces.Box(low=low, high=high, dtype=np.float64)


ACTION_SPACE = spaces.Box(low=-1.0, high=1.0, shape=(1,), dtype=np.float64)


def as_action(action: Any) -> Array:
    """An action as a float64 array (errors become :class:`ActionError`); a complex
    action is refused, not cut to its real part."""
    if np.iscomplexobj(action):
        raise ActionError(f"action {action!r} is complex, not a float array")
    try:
        return np.asarray(action, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ActionError(f"action {action!r} is not a float array: {e}") from e


class PathFollowingEnv(gym.Env[Array, Array]):
    """Path following with an MSS vessel, stepped by Helmsman's Rust core.

    Built from the keyword form (``vessel`` = "mariner" | "tanker" | "container",
    ``path`` = "straight" | "curved" | "table2", ``observation`` = "minimal" |
    "extended", ``current`` = "none" | "random" | (speed m/s, direction rad)), which takes
    the shipped ``configs/envs/<path>-<observation>.toml`` ("table2": the straight file on
    the thesis's straight benchmark path, the Table 2 waypoints; "curved" is already the
    curved benchmark, the Table 3 spline, doubled for the tanker), or from ``config``, the
    path of such a TOML file. The action is the normalised rudder command a ∈ [-1, 1] (shape (1,));
    observations are float64 in SI units and radians; ``info`` carries the physical state
    (see ``helmsman._core`` docs: ``state``, ``north``, ``east``, ``psi``, ``u``, ``v``,
    ``r``, ``y_e``, ``rudder_angle``, ... and ``episode_seed``).

    ``reset(seed=s)`` gives exactly the Rust episode of seed ``s``; ``seed`` given here
    is used by the first ``reset()`` without a seed.

    ``residual="los"`` (or "ilos", "alos") makes the action a correction to that LOS
    autopilot's, as the project's residual experiments train it: the applied rudder
    action is ``clip(u_los + authority * a, -1, 1)`` (``authority`` in (0, 2], default
    0.5), ``u_los`` the autopilot's action for the step (built-in tuning, or
    ``residual_config``, a file in the format of the repository's ``configs/los.toml``).
    The zero action then steers exactly as the autopilot does.

    ``render_mode="rgb_array"``: ``render()`` returns the frame of the episode so far, a
    ``(render_height, render_width, 3)`` ``uint8`` RGB array (default 480 × 640), north up
    and east to the right: the path (dark grey), the trail of the vessel's positions
    (blue) and its hull outline (red, to scale but at least 16 pixels long and 6 wide). The view
    is the trail's bounding box, at least 20 ship lengths wide, with a 10 % margin.
    """

    metadata: dict[str, Any] = {"render_modes": RENDER_MODES, "render_fps": 1}

    def __init__(self, vessel: str = "mariner", path: str = "straight",
                 observation: str = "minimal", current: Any = "none", *,
                 config: str | os.PathLike[str] | None = None, seed: int | None = None,
                 max_steps: int | None = None, current_speed: float = 0.0,
                 current_direction: float = 0.0, render_mode: str | None = None,
                 render_width: int = 640, render_height: int = 480,
                 residual: str | None = None, authority: float = 0.5,
                 residual_config: str | os.PathLike[str] | None = None) -> None:
        if render_mode is not None and render_mode not in RENDER_MODES:
            raise ConfigError(f"render_mode = {render_mode!r} is not allowed; "
                              f"expected None or one of {RENDER_MODES}")
        self.render_mode = render_mode
        self.render_width = int(render_width)
        self.render_height = int(render_height)
        self._core = build_core(vessel, path, observation, current, current_speed,
                                current_direction, config, max_steps)
        if residual is not None:
            self._core.set_residual_los(residual, float(authority), residual_config)
        # One frame per control interval of the environment's own dt.
        self.metadata = {**type(self).metadata, "render_fps": 1.0 / self._core.dt}
        if render_mode is not None:
            # Checks the frame size now rather than at the first render().
            _core.check_render_size(self.render_width, self.render_height)
        self.observation_space = box(self._core.observation_low(), self._core.observation_high())
        self.action_space = ACTION_SPACE
        self.observation_names = self._core.observation_names()
        self.state_names = self._core.state_names()
        self._initial_seed = seed

    @property
    def config_toml(self) -> str:
        """The full configuration of the environment, as TOML."""
        return self._core.config_toml()

    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[Array, Info]:
        if seed is None and self._initial_seed is not None:
            seed, self._initial_seed = self._initial_seed, None
        super().reset(seed=seed)
        episode_seed = seed if seed is not None else _seeding.draw(self.np_random)
        return self._core.reset(episode_seed, **episode_options(options))

    def step(self, action: Any) -> tuple[Array, float, bool, bool, Info]:
        return self._core.step(as_action(action))

    def render(self) -> npt.NDArray[np.uint8] | None:
        """The ``rgb_array`` frame of the episode so far (see the class docs), or ``None``
        (with Gymnasium's warning) when the environment was made without a render mode.
        Raises :class:`EpisodeError` before the first ``reset``."""
        if self.render_mode is None:
            gym.logger.warn("render() was called without a render mode; make the "
                            "environment with render_mode=\"rgb_array\"")
            return None
        return self._core.render(self.render_width, self.render_height)


def make_env(vessel: str = "mariner", path: str = "straight", observation: str = "minimal",
             current: Any = "none", **kwargs: Any) -> PathFollowingEnv:
    """``helmsman.make_env(vessel="mariner", path="straight", observation="extended",
    current="random", seed=0)``, or ``make_env(config="configs/envs/straight-minimal.toml")``:
    a :class:`PathFollowingEnv` (unwrapped; ``gymnasium.make("helmsman/PathFollowing-v0",
    ...)`` gives the same environment with Gymnasium's checking wrappers)."""
    return PathFollowingEnv(vessel, path, observation, current, **kwargs)
