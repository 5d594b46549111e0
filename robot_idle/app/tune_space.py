"""What a tuning run may change, as data: configs/tuning/*.yaml.

A tuning file names the objective, its options, and the tunable parameters: which key of
which file (``behaviour`` = the behaviour settings, ``moods/NAME`` = a mood file) and its range.
A trial's values are written into copies of the base files, in place in their text so the
comments stay, and each copy is loaded through the project's own validated loaders before it
is used: a range that leaves a key's schema is a one-line ConfigError at start, not a crash
in trial 37.
"""

from __future__ import annotations

import math
import re
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import pydantic

from robot_idle.app.settings import default_settings_path, load_settings
from robot_idle.config.loader import StrictModel, load_yaml_model, parse_yaml
from robot_idle.errors import ConfigError
from robot_idle.pipeline.gestures.moods import default_moods_dir, default_settings_file, load_mood_library

BEHAVIOUR_FILE = "behaviour"
_KEY = re.compile(r"^[a-z_][a-z0-9_]*(\.[a-z_][a-z0-9_]*)*(\[\d+\])?$")
_FILE = re.compile(r"^(behaviour|moods/[a-z][a-z0-9_\-]*)$")


class Parameter(StrictModel):
    """One tunable value: ``key`` (dotted, ``[i]`` for a list element) in ``file``, within [low, high]."""

    file: str = pydantic.Field(description="behaviour, or moods/NAME for configs/moods/NAME.yaml")
    key: str
    low: float
    high: float
    log: bool = False
    integer: bool = False

    @pydantic.field_validator("file")
    @classmethod
    def _file(cls, v: str) -> str:
        if not _FILE.match(v):
            raise ValueError("expected 'behaviour' or 'moods/NAME'")
        return v

    @pydantic.field_validator("key")
    @classmethod
    def _key(cls, v: str) -> str:
        if not _KEY.match(v):
            raise ValueError("expected a dotted key such as feedback.gain_per_s or posture.pelvis_xyz_m[0]")
        return v

    @pydantic.model_validator(mode="after")
    def _range(self) -> Parameter:
        if not (math.isfinite(self.low) and math.isfinite(self.high) and self.low < self.high):
            raise ValueError(f"need low < high, got [{self.low}, {self.high}]")
        if self.log and self.low <= 0:
            raise ValueError("a log range needs low > 0")
        return self

    @property
    def name(self) -> str:
        """The Optuna parameter name: file and key."""
        return f"{self.file}:{self.key}"


class PushOptions(StrictModel):
    """The push objective: bisection of the largest survived trunk impulse per direction."""

    behaviour: str = "alive"
    mood: str | None = None
    directions_deg: tuple[float, ...] = (0.0, 90.0, 180.0, 270.0)
    iterations: int = pydantic.Field(4, ge=1, le=10)
    max_impulse_ns: float = pydantic.Field(3.0, gt=0)
    push_at_s: float = pydantic.Field(2.5, gt=0, description="after the gestures' fade-in, so a posture counts")
    settle_s: float = pydantic.Field(1.5, gt=0, description="no fall this long after the push = survived")
    seed: int = 1
    max_slip_mm: float = pydantic.Field(2.0, gt=0, description="quiet stance: stance-foot slip allowed")
    strategies: dict[str, bool] = pydantic.Field(
        default_factory=dict,
        description="balance.strategies switched for the study, e.g. {step: true} to tune stepping",
    )

    @property
    def strategy_overrides(self) -> tuple[tuple[str, bool], ...]:
        return tuple(sorted(self.strategies.items()))


class AliveOptions(StrictModel):
    """The alive objective: repetition and distinctness of the moods across seeds."""

    moods: tuple[str, ...] | None = None  # default: every mood in the moods directory
    seconds: float = pydantic.Field(60.0, ge=20.0, description="measured stance per mood and seed, after settling")
    train_seed: int = 0
    test_seed: int = 1
    max_repetition: float = pydantic.Field(0.5, gt=0, le=1)
    max_slip_mm: float = pydantic.Field(3.0, gt=0, description="stance-foot slip allowed in any run")
    motion_weight: float = pydantic.Field(0.5, ge=0, le=1, description="share of the score from motion-only")


class WalkOptions(StrictModel):
    """The walk objective: velocity tracking and loaded-foot slip over a few constant commands."""

    mood: str | None = None
    commands: tuple[tuple[float, float, float], ...] = pydantic.Field(
        ((0.1, 0.0, 0.0), (0.0, 0.0, 0.3)),
        min_length=1,
        description="(forward m/s, left m/s, turn rad/s), each held from 1 s to the end of its run",
    )
    seconds: float = pydantic.Field(10.0, ge=4.0, description="each run; the velocity is averaged from 3 s on")
    seed: int = 0
    max_slip_mm: float = pydantic.Field(8.0, gt=0, description="a loaded sole travelling further is a violation")
    slip_weight: float = pydantic.Field(
        0.2, ge=0, description="score = 1 - mean tracking error - slip_weight x largest slip / max_slip_mm"
    )
    ladder_m_s: tuple[float, ...] = pydantic.Field(
        (),
        description="forward speeds tried in order after the study, on the base files and the best trial "
        "(the highest held without a fall goes in the before/after table); empty: not measured",
    )

    @pydantic.field_validator("commands")
    @classmethod
    def _moving(cls, v: tuple[tuple[float, float, float], ...]) -> tuple[tuple[float, float, float], ...]:
        if any(not any(c) for c in v):
            raise ValueError("a command of all zeros has no velocity to track")
        return v


class TuningSpace(StrictModel):
    description: str = ""
    objective: Literal["push", "walk", "alive"]
    push: PushOptions = PushOptions()
    alive: AliveOptions = AliveOptions()
    walk: WalkOptions = WalkOptions()
    parameters: tuple[Parameter, ...] = pydantic.Field(min_length=1)

    @pydantic.model_validator(mode="after")
    def _unique(self) -> TuningSpace:
        names = [p.name for p in self.parameters]
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise ValueError(f"parameters listed twice: {', '.join(twice)}")
        return self


def default_spaces_dir() -> Path:
    return default_settings_path().parent / "tuning"


def load_space(path_or_name: Path | str) -> tuple[TuningSpace, Path]:
    """A tuning file by path, or by name in the shipped configs/tuning/."""
    path = Path(path_or_name)
    if not path.suffix:
        path = default_spaces_dir() / f"{path_or_name}.yaml"
    return load_yaml_model(path, TuningSpace), path


@dataclass(frozen=True)
class BaseFiles:
    """What a trial starts from: a behaviour file and a moods directory (with its gestures.yaml)."""

    behaviour: Path
    moods_dir: Path
    gestures_file: Path

    @classmethod
    def shipped(cls, behaviour: Path | None = None, moods_dir: Path | None = None) -> BaseFiles:
        return cls(
            Path(behaviour) if behaviour is not None else default_settings_path(),
            Path(moods_dir) if moods_dir is not None else default_moods_dir(),
            default_settings_file(),
        )

    def source(self, file: str) -> Path:
        if file == BEHAVIOUR_FILE:
            return self.behaviour
        return self.moods_dir / f"{file.split('/', 1)[1]}.yaml"


@dataclass(frozen=True)
class TrialFiles:
    """A trial's own copies: pass ``behaviour`` as the settings path and ``moods_dir`` to the simulation."""

    behaviour: Path
    moods_dir: Path


def format_number(value: float, integer: bool = False) -> str:
    """A number as YAML reads it back as the same type (PyYAML needs '1.0e-05', not '1e-05')."""
    if integer:
        return str(int(round(value)))
    text = f"{value:.6g}"
    if "e" in text:
        mantissa, exponent = text.split("e")
        if "." not in mantissa:
            mantissa += ".0"
        return f"{mantissa}e{exponent}"
    return text if "." in text or "inf" in text or "nan" in text else text + ".0"


_LINE = re.compile(r"^(\s*)([A-Za-z_][\w\-]*):(.*)$")


def _split_comment(rest: str) -> tuple[str, str]:
    i = rest.find("#")
    return (rest, "") if i < 0 else (rest[:i], rest[i:])


def _replace_value(text: str, index: int | None, new: str) -> str | None:
    """Replace a scalar (or element ``index`` of a flow list) at the start of ``text``."""
    lead = len(text) - len(text.lstrip())
    body = text[lead:]
    if index is None:
        m = re.match(r"[^,}\]\s]+", body)
        return None if not m or body.startswith("[") or body.startswith("{") else text[:lead] + new + body[m.end() :]
    m = re.match(r"\[([^\]]*)\]", body)
    if not m:
        return None
    items = m.group(1).split(",")
    if index >= len(items):
        return None
    items[index] = (" " if index else "") + new
    return text[:lead] + "[" + ",".join(items) + "]" + body[m.end() :]


def _parse_key(key: str) -> tuple[list[str], int | None]:
    m = re.fullmatch(r"(.*?)(?:\[(\d+)\])?", key)
    if m is None:  # the _KEY pattern admits nothing this does not match
        raise ConfigError("tuning file", key, "not a dotted key")
    return m.group(1).split("."), (int(m.group(2)) if m.group(2) else None)


def patch_yaml_text(text: str, key: str, value: float, integer: bool = False) -> str | None:
    """``text`` with ``key`` set to ``value``, everything else (comments included) as it was.

    A key the file leaves to its schema default is added under its section (the section too, if
    missing). None if the key is written in a form this cannot edit (a flow mapping holding the
    key's parent, a list element the file does not write out)."""
    parts, index = _parse_key(key)
    new = format_number(value, integer)
    lines = text.splitlines(keepends=True)
    stack: list[tuple[int, str]] = []
    # path -> (line of its key, indent, whether a block mapping follows it)
    openers: dict[tuple[str, ...], tuple[int, int, bool]] = {}
    for n, line in enumerate(lines):
        lm = _LINE.match(line)
        if not lm or line.lstrip().startswith("#"):
            continue
        indent = len(lm.group(1))
        while stack and stack[-1][0] >= indent:
            stack.pop()
        stack.append((indent, lm.group(2)))
        path = [k for _, k in stack]
        value_part, comment = _split_comment(lm.group(3))
        openers.setdefault(tuple(path), (n, indent, not value_part.strip()))
        if path == parts:
            replaced = _replace_value(value_part, index, new)
            if replaced is None:
                return None
            ending = "\n" if line.endswith("\n") else ""
            lines[n] = f"{lm.group(1)}{lm.group(2)}:{replaced}{comment}".rstrip("\n") + ending
            return "".join(lines)
        if len(path) < len(parts) and parts[: len(path)] == path and value_part.strip().startswith("{"):
            rest = parts[len(path) :]
            if len(rest) != 1:
                return None
            km = re.search(rf"([{{,]\s*){re.escape(rest[0])}:", value_part)
            if not km:
                return None
            replaced = _replace_value(value_part[km.end() :], index, new)
            if replaced is None:
                return None
            ending = "\n" if line.endswith("\n") else ""
            lines[n] = f"{lm.group(1)}{lm.group(2)}:{value_part[: km.end()]}{replaced}{comment}".rstrip("\n") + ending
            return "".join(lines)
    if index is not None:
        return None
    return _insert_key(lines, openers, parts, new)


def _insert_key(
    lines: list[str], openers: dict[tuple[str, ...], tuple[int, int, bool]], parts: list[str], new: str
) -> str | None:
    """Add ``parts`` = ``new`` below the deepest section of it the file has (a block mapping)."""
    depth = max((k for k in range(1, len(parts)) if tuple(parts[:k]) in openers), default=0)
    if depth:
        n, indent, block = openers[tuple(parts[:depth])]
        if not block:
            return None  # its parent is a scalar or a flow mapping
        end, child = n, indent + 2
        for m in range(n + 1, len(lines)):
            stripped = lines[m].strip()
            if not stripped or stripped.startswith("#"):
                continue
            line_indent = len(lines[m]) - len(lines[m].lstrip())
            if line_indent <= indent:
                break
            if end == n:
                child = line_indent
            end = m
        at, step = end + 1, child - indent
    else:
        at, indent, step = len(lines), -2, 2
    if at > 0 and not lines[at - 1].endswith("\n"):
        lines[at - 1] += "\n"
    added = []
    for k, part in enumerate(parts[depth:]):
        pad = " " * (indent + step * (k + 1))
        last = depth + k == len(parts) - 1
        added.append(
            f"{pad}{part}: {new}  # added by robot-idle tune (the schema's default before)\n"
            if last
            else f"{pad}{part}:\n"
        )
    return "".join(lines[:at] + added + lines[at:])


def _get(data: Any, key: str) -> Any:
    parts, index = _parse_key(key)
    for part in parts:
        if not isinstance(data, dict) or part not in data:
            return None
        data = data[part]
    if index is not None:
        return data[index] if isinstance(data, list) and index < len(data) else None
    return data


def _attribute(model: Any, key: str) -> Any:
    """A value of a validated settings object by dotted key (None where there is no such field)."""
    parts, index = _parse_key(key)
    for part in parts:
        model = getattr(model, part, None)
        if model is None:
            return None
    if index is not None:
        return model[index] if isinstance(model, (list, tuple)) and index < len(model) else None
    return model


def set_in_text(text: str, where: str, key: str, value: float, integer: bool = False) -> str:
    """Patch ``key`` in a file's text, check that YAML reads the new value back, else a ConfigError."""
    patched = patch_yaml_text(text, key, value, integer)
    if patched is None:
        raise ConfigError(
            where, key, "not found as a plain value in this file (write it out in the base file to tune it)"
        )
    read = _get(parse_yaml(patched), key)
    if not isinstance(read, (int, float)) or not math.isclose(float(read), value, rel_tol=1e-5, abs_tol=1e-12):
        raise ConfigError(where, key, f"could not be rewritten in place (read back {read!r}, wanted {value})")
    return patched


def current_value(base: BaseFiles, parameter: Parameter) -> float | None:
    """The base file's value of a parameter; where the file leaves it out, the value its loader
    gives it (the schema's default). None if neither has a number there."""
    value = _get(parse_yaml(base.source(parameter.file).read_text(encoding="utf-8")), parameter.key)
    if value is None:
        if parameter.file == BEHAVIOUR_FILE:
            value = _attribute(load_settings(base.behaviour), parameter.key)
        else:
            mood = load_mood_library(base.moods_dir, base.gestures_file).get(parameter.file.split("/", 1)[1])
            value = _attribute(mood, parameter.key)
    return float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else None


def write_trial_files(
    space: TuningSpace, base: BaseFiles, values: dict[str, float], directory: Path, validate: bool = True
) -> TrialFiles:
    """Copies of the base files in ``directory`` with ``values`` (by parameter name) written in."""
    directory = Path(directory)
    moods = directory / "moods"
    if moods.exists():
        shutil.rmtree(moods)
    moods.mkdir(parents=True)
    for path in base.moods_dir.glob("*.yaml"):
        shutil.copyfile(path, moods / path.name)
    behaviour = directory / "behaviour.yaml"
    shutil.copyfile(base.behaviour, behaviour)
    texts: dict[str, str] = {}
    for p in space.parameters:
        if p.name not in values:
            continue
        target = behaviour if p.file == BEHAVIOUR_FILE else moods / f"{p.file.split('/', 1)[1]}.yaml"
        if not target.is_file():
            raise ConfigError(str(base.source(p.file)), p.key, "the file to tune is not there")
        text = texts.get(p.file, target.read_text(encoding="utf-8"))
        texts[p.file] = set_in_text(text, str(base.source(p.file)), p.key, values[p.name], p.integer)
    for file, text in texts.items():
        target = behaviour if file == BEHAVIOUR_FILE else moods / f"{file.split('/', 1)[1]}.yaml"
        target.write_text(text, encoding="utf-8")
    if validate:
        # The project's own loaders: a value outside a key's schema is named here, with its file.
        load_settings(behaviour)
        load_mood_library(moods, base.gestures_file)
    return TrialFiles(behaviour, moods)


def check_space(space: TuningSpace, space_path: Path, base: BaseFiles, scratch: Path) -> None:
    """Each parameter at its low and at its high end must give valid files; else one line naming both files."""
    for p in space.parameters:
        for end in (p.low, p.high):
            try:
                write_trial_files(space, base, {p.name: end}, scratch)
            except ConfigError as exc:
                raise ConfigError(
                    str(space_path), f"parameters[{p.name}]", f"range end {end} is refused: {exc}"
                ) from None
