"""The node's configuration without ROS: defaults, validation, and the tires it builds.

``tire_node`` declares these parameters with rclpy descriptors; ``tire-bag replay`` reads the
same YAML file (the ``ros__parameters`` of ``/**`` or of ``tire_node``) and builds the same
:class:`~tire_model.tire_grid.TireGrid`, so the two cannot drift apart.
"""
from __future__ import annotations

from . import tire_properties
from .tire_grid import TireGrid
from .transient import Tire

DEFAULT_WHEELS = ["front_left", "front_right", "rear_left", "rear_right"]
# name: (default, description, (lo, hi) or choices or None, settable at run time)
GLOBAL = {
    "wheels": (DEFAULT_WHEELS, "wheel names; topics are wheels/<name>/...", None, False),
    "rate_hz": (100.0, "timer rate [Hz] (a double: write 100.0)", (1.0, 10000.0), True),
    "substep_s": (0.001, "model substep [s]", (1e-5, 0.1), False),
    "model": ("transient", "tyre model", ("transient", "steady"), True),
    "relaxation": ("auto", "relaxation lengths: report eq. 26-27 (pac2002), 28-29 (pacejka, "
                   "carcass stiffness from the parameters or an MF 6.x file), auto: pac2002 "
                   "if the file has PTX/PTY, else pacejka", ("auto", "pac2002", "pacejka"),
                   False),
    "carcass_stiffness_x": (0.0, "C_Fx [N/m] for relaxation 'pacejka'", (0.0, 1e9), False),
    "carcass_stiffness_y": (0.0, "C_Fy [N/m] for relaxation 'pacejka'", (0.0, 1e9), False),
    "road_height": (0.0, "height of the flat road in the world frame [m]", (-1e4, 1e4), True),
    "friction_scale": (1.0, "multiplies LMUX and LMUY", (0.01, 10.0), True),
    "input_timeout_s": (0.5, "input older than this is stale [s]", (0.001, 3600.0), True),
    "max_catchup_s": (1.0, "a clock jump forward beyond this resets the tyres [s]",
                      (0.001, 3600.0), False),
    "load_source": ("deflection", "vertical load: from the wheel pose over the road, or "
                    "prescribed on wheels/<w>/load", ("deflection", "topic"), False),
    "world_frame": ("odom", "frame_id the wheel states must be given in", None, False),
    "input_reliability": ("best_effort", "QoS reliability of the subscriptions",
                          ("best_effort", "reliable"), False),
    "executor": ("events", "rclpy executor", ("events", "single_threaded"), False),
    "step_on_input": (False, "also advance as soon as every active wheel's input for the "
                      "next substep has arrived (lower latency; same results)", None, False),
}
PER_WHEEL = {
    "tir": ("default_car.tir", "path of the .tir file, or a shipped file's name"),
    "side": (None, "mounted side: left, right, or empty for 'as the file'"),
    "frame": (None, "child_frame_id of the wheel state (y axis = spin axis)"),
    "pressure": (0.0, "inflation pressure [Pa] for MF 6.x files; 0: the file's INFLPRES"),
}


class ConfigError(ValueError):
    """An invalid parameter: the message names it."""


def wheel_defaults(wheel: str) -> dict:
    side = "left" if "left" in wheel else ("right" if "right" in wheel else "")
    return {"tir": "default_car.tir", "side": side, "frame": wheel, "pressure": 0.0}


def check(name: str, value) -> None:
    """Raise ConfigError if ``value`` is not valid for the global parameter ``name``."""
    default, _, rule, _ = GLOBAL[name]
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ConfigError(f"parameter '{name}' must be true or false, is {value!r}")
    elif isinstance(default, float):
        if isinstance(value, bool) or not isinstance(value, float):
            raise ConfigError(f"parameter '{name}' must be a double (write {value}.0 for an "
                              f"integer), is {value!r}")
        lo, hi = rule
        if not lo <= value <= hi:
            raise ConfigError(f"parameter '{name}' = {value} is outside [{lo}, {hi}]")
    elif isinstance(rule, tuple) and value not in rule:
        raise ConfigError(f"parameter '{name}' is {value!r}; expected one of "
                          f"{', '.join(rule)}")


def from_yaml(path: str) -> dict:
    """Parameters of a node YAML file (``/**`` or ``tire_node`` entries), defaults filled in
    and validated: {global name: value, 'wheel_cfg': {wheel: {tir, side, frame}}}."""
    import yaml
    try:
        with open(path) as fh:
            doc = yaml.safe_load(fh) or {}
    except (OSError, yaml.YAMLError) as exc:
        raise ConfigError(f"{path}: cannot read: {exc}") from None
    raw: dict = {}
    for key in ("/**", "tire_node", "/tire_node"):
        raw.update((doc.get(key) or {}).get("ros__parameters", {}))
    cfg = {name: raw.get(name, default) for name, (default, *_) in GLOBAL.items()}
    for name in GLOBAL:
        if name != "wheels":
            check(name, cfg[name])
    wheels = list(cfg["wheels"])
    if not wheels or len(set(wheels)) != len(wheels):
        raise ConfigError(f"parameter 'wheels' must be distinct names, is {wheels}")
    cfg["wheel_cfg"] = {}
    for w in wheels:
        given = raw.get(w) or {}
        merged = {**wheel_defaults(w), **{k: v for k, v in given.items() if k in PER_WHEEL}}
        cfg["wheel_cfg"][w] = wheel_config(w, merged)
    return cfg


def wheel_config(wheel: str, values: dict) -> dict:
    side = values.get("side") or ""
    if side not in ("left", "right", ""):
        raise ConfigError(f"parameter '{wheel}.side' is {side!r}; expected left, right or ''")
    pressure = values.get("pressure", 0.0)
    if isinstance(pressure, bool) or not isinstance(pressure, (int, float)) or pressure < 0 \
            or pressure != pressure:
        raise ConfigError(f"parameter '{wheel}.pressure' is {pressure!r}; expected a pressure "
                          "in Pa >= 0 (0: the file's INFLPRES)")
    return {"tir": values["tir"], "side": side or None, "frame": values["frame"],
            "pressure": float(pressure) or None}


def make_tire(cfg: dict, wheel: str, params: tire_properties.TireParameters) -> Tire:
    """The Tire of ``wheel`` as the node builds it."""
    try:
        return Tire(params, model=cfg["model"], relaxation_form=cfg["relaxation"],
                    c_fx=cfg["carcass_stiffness_x"] or None,
                    c_fy=cfg["carcass_stiffness_y"] or None,
                    side=cfg["wheel_cfg"][wheel]["side"], friction_scale=cfg["friction_scale"],
                    pressure=cfg["wheel_cfg"][wheel]["pressure"])
    except ValueError as exc:
        raise ConfigError(f"wheel {wheel}: {exc}") from None


def load_tires(cfg: dict, warn=None) -> dict[str, tire_properties.TireParameters]:
    """The parameter files of every wheel (TirError names a broken one)."""
    out = {}
    for w, wc in cfg["wheel_cfg"].items():
        out[w] = tire_properties.load(tire_properties.resolve(wc["tir"]))
        for message in out[w].warnings if warn else ():
            warn(message)
    return out


def build_grid(cfg: dict, tir: dict[str, tire_properties.TireParameters]) -> TireGrid:
    tires = {w: make_tire(cfg, w, tir[w]) for w in cfg["wheel_cfg"]}
    return TireGrid(tires, cfg["substep_s"], cfg["input_timeout_s"], cfg["max_catchup_s"])
