"""Safe YAML loading into typed pydantic models, with one-line errors.

Every config file in the project goes through ``load_yaml_model``: YAML is parsed with
``yaml.safe_load`` only, unknown keys are rejected by the models (``extra="forbid"``),
and any problem becomes a ``ConfigError`` naming the file, the key path, the bad value
and what is allowed.
"""

from __future__ import annotations

import re
import types
import typing
from collections.abc import Mapping
from pathlib import Path
from typing import Any, ClassVar, TypeVar

import pydantic
import yaml
from pydantic_core import ErrorDetails, InitErrorDetails, PydanticCustomError

from robot_idle.errors import ConfigError

ModelT = TypeVar("ModelT", bound=pydantic.BaseModel)


# The error type of a list too short or too long for its tuple: its message says it all, with no "bad value".
_WRONG_LENGTH = "wrong_length"


class _Refused(typing.NamedTuple):
    inside: tuple[int | str, ...]  # where in the field's value: list indices, mapping keys
    value: Any
    kind: str  # the error type
    message: str


def _is_number(option: Any) -> bool:
    return isinstance(option, (int, float)) and not isinstance(option, bool)


def _refused(annotation: Any, value: Any) -> _Refused | None:
    """What pydantic's lax mode would misread in ``value`` for ``annotation``: a bool or a str where a number goes,
    in a list or mapping too (it reads True as 1.0 and "1e9" as 1e9), or a list of another length than a fixed
    tuple's (it names the first absent position a missing key). None if there is nothing of the kind; pydantic
    checks the rest."""
    origin = typing.get_origin(annotation)
    args = typing.get_args(annotation)
    if origin is typing.Annotated:
        return _refused(args[0], value)
    if origin in (typing.Union, types.UnionType):
        if value is None:
            return None
        found = [_refused(option, value) for option in args if option is not type(None)]
        # Refused only where no alternative would take it (a str | float takes a str), in the first one's words.
        return found[0] if found and all(f is not None for f in found) else None
    if annotation in (int, float):
        if isinstance(value, (bool, str)):
            return _Refused(
                (), value, "not_a_number", "must be an integer" if annotation is int else "must be a number"
            )
        return None
    if origin is typing.Literal:
        # True == 1: pydantic takes True for Literal[1, -1], even in strict mode. A str it refuses itself.
        if isinstance(value, bool) and all(_is_number(option) for option in args):
            return _Refused((), value, "not_a_number", f"must be one of: {', '.join(repr(a) for a in args)}")
        return None
    if origin in (tuple, list) and isinstance(value, (list, tuple)):
        if origin is tuple and args and args[-1] is not Ellipsis:  # tuple[float, float]: one annotation each
            if len(value) != len(args):
                return _Refused((), value, _WRONG_LENGTH, f"expected {len(args)} values, got {len(value)}")
            items = list(zip(args, value))
        else:  # tuple[float, ...], list[float]
            items = [(args[0] if args else Any, item) for item in value]
        for i, (item_annotation, item) in enumerate(items):
            inner = _refused(item_annotation, item)
            if inner is not None:
                return inner._replace(inside=(i, *inner.inside))
        return None
    if origin is dict and isinstance(value, dict) and len(args) == 2:
        for key, item in value.items():
            inner = _refused(args[1], item)
            if inner is not None:
                return inner._replace(inside=(key, *inner.inside))
    return None


class StrictModel(pydantic.BaseModel):
    """Base for config models: frozen, unknown keys rejected, no bool or str taken for a number, and no NaN or
    infinity (YAML's .nan and .inf): a NaN passes no range check, so it would be named by the bound it is not
    under, and no setting here has a use for one."""

    # Lax, not strict: strict mode would refuse what YAML rightly gives, a list for a tuple. _refuse_misread
    # keeps numbers to numbers instead.
    model_config = pydantic.ConfigDict(extra="forbid", frozen=True, strict=False, allow_inf_nan=False)
    # Keys this section no longer has, each with what replaced it ("range_soles (sole widths)"): an old file
    # gets a one-line error naming the new key, not only the list of valid ones.
    replaced_keys: ClassVar[Mapping[str, str]] = {}

    # A check of the whole section, not a field validator on every field: pydantic allows none on the field a
    # tagged union (the hardware file's imu.kind) is told apart by.
    @pydantic.model_validator(mode="wrap")
    @classmethod
    def _refuse_misread(cls, data: Any, handler: pydantic.ModelWrapValidatorHandler[Any]) -> Any:
        refused = _misread_values(cls, data) if isinstance(data, dict) else []
        if not refused:
            return handler(data)
        # The section's other problems as well, for check to list them all; pydantic's own word on a key
        # refused here is left out (it took True for 1.0, or says again that 'fast' is no number).
        keys = {error["loc"][0] for error in refused}
        others: list[InitErrorDetails] = []
        try:
            handler(data)
        except pydantic.ValidationError as exc:
            others = [_reraised(e) for e in exc.errors() if not (e["loc"] and e["loc"][0] in keys)]
        # Raised as a ValidationError, each problem at its own key (pydantic prefixes the section's path).
        raise pydantic.ValidationError.from_exception_data(cls.__name__, refused + others)


def _misread_values(model: type[pydantic.BaseModel], data: dict[Any, Any]) -> list[InitErrorDetails]:
    """Each value of the section ``data`` that ``_refused`` refuses, as an error at its key."""
    errors = []
    for key, value in data.items():
        field = model.model_fields.get(key)  # an unknown key is extra="forbid"'s to name
        found = _refused(field.annotation, value) if field is not None else None
        if found is not None:
            errors.append(
                InitErrorDetails(
                    type=PydanticCustomError(found.kind, found.message), loc=(key, *found.inside), input=found.value
                )
            )
    return errors


def _reraised(error: ErrorDetails) -> InitErrorDetails:
    """One of pydantic's errors, to raise again beside StrictModel's own: its type, words, key and value kept."""
    return InitErrorDetails(
        type=PydanticCustomError(error["type"], error["msg"]), loc=error["loc"], input=error["input"]
    )


# libyaml's safe loader where PyYAML was built with it (the wheels are): the same documents as the pure-Python
# one, about 100x faster (the mood files: 3 ms against 0.1-0.5 s here), which live tuning re-reads at each save.
_SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _Loader(_SAFE_LOADER):  # type: ignore[misc,valid-type]
    """The safe loader, reading ``5e-05`` and ``1e9`` as the numbers they are: YAML 1.1 (PyYAML) reads an exponent
    without a dot and a sign as text, which the number check would then refuse (docs/config.md prints 5e-05)."""


yaml.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."),
    Loader=_Loader,
)


def parse_yaml(text: str) -> Any:
    """YAML text, safely, as the config files are read (exponents as numbers); errors are yaml's."""
    return yaml.load(text, Loader=_Loader)


def read_yaml(path: Path) -> Any:
    """Parse a YAML file safely; a missing file or bad syntax is a ConfigError."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(str(path), "", "file not found") from None
    except OSError as exc:
        raise ConfigError(str(path), "", f"cannot read: {exc.strerror}") from None
    try:
        return parse_yaml(text)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else "?"
        raise ConfigError(str(path), "", f"invalid YAML at {where}: {exc.problem}") from None
    except yaml.YAMLError as exc:
        raise ConfigError(str(path), "", f"invalid YAML: {exc}") from None


def _key_path(loc: tuple[Any, ...]) -> str:
    parts: list[str] = []
    for item in loc:
        if isinstance(item, int):
            parts.append(f"[{item}]")
        else:
            parts.append(("." if parts else "") + str(item))
    return "".join(parts)


def key_path(loc: tuple[Any, ...]) -> str:
    """A validation location as the dotted key path users write (``joints.l_knee.limits_rad``)."""
    return _key_path(loc)


def allowed_keys(model: type[pydantic.BaseModel], loc: tuple[Any, ...]) -> list[str] | None:
    """The keys valid beside the last element of ``loc`` in ``model``."""
    return _allowed_keys(model, loc)


def _allowed_keys(model: type[pydantic.BaseModel], loc: tuple[Any, ...]) -> list[str] | None:
    """The keys valid beside the last element of ``loc``, walking nested models (None if unknown)."""
    section = _section_model(model, loc)
    return list(section.model_fields) if section is not None else None


def _section_model(model: type[pydantic.BaseModel], loc: tuple[Any, ...]) -> type[pydantic.BaseModel] | None:
    """The model whose key the last element of ``loc`` is (None if unknown)."""
    current: Any = model
    skip_key = False
    for item in loc[:-1]:
        if skip_key or isinstance(item, int):
            skip_key = False
            continue
        if not (isinstance(current, type) and issubclass(current, pydantic.BaseModel)):
            return None
        field = current.model_fields.get(str(item))
        if field is None:
            return None
        current = field.annotation
        if typing.get_origin(current) is dict:
            current = typing.get_args(current)[1]
            skip_key = True
        elif typing.get_origin(current) in (typing.Union, types.UnionType):
            options = [a for a in typing.get_args(current) if a is not type(None)]
            current = options[0] if len(options) == 1 else None
    if isinstance(current, type) and issubclass(current, pydantic.BaseModel):
        return current
    return None


def describe_validation_error(error: ErrorDetails, model: type[pydantic.BaseModel] | None = None) -> str:
    """One validation error in the project's words (no validation-library internals)."""
    kind = error.get("type", "")
    value = error.get("input")
    loc = tuple(error.get("loc", ()))
    if kind == "extra_forbidden":
        section = _section_model(model, loc) if model is not None and loc else None
        if section is not None and issubclass(section, StrictModel) and str(loc[-1]) in section.replaced_keys:
            return f"no longer a key: write {section.replaced_keys[str(loc[-1])]} instead"
        allowed = _allowed_keys(model, loc) if model is not None else None
        if allowed:
            return f"unknown key; valid keys here: {', '.join(allowed)}"
        return "unknown key (check its spelling against docs/config.md)"
    if kind == "missing":
        return "required key is missing"
    if kind == _WRONG_LENGTH:
        return str(error.get("msg"))
    shown = repr(value)
    if len(shown) > 60:
        shown = shown[:57] + "..."
    if kind in ("model_type", "model_attributes_type", "dict_type"):
        inner = _allowed_keys(model, loc + ("?",)) if model is not None else None
        keys = f" with keys from: {', '.join(inner)}" if inner else ""
        return f"bad value {shown}: expected a mapping{keys}"
    message = str(error.get("msg", "invalid value"))
    # pydantic's phrasing, turned into the project's: "Value error, x" -> "x", "Input should be" -> "must be".
    message = message.removeprefix("Value error, ").replace("Input should be", "must be")
    if isinstance(value, dict):  # a check across a whole section: the message names what is wrong
        return message
    return f"bad value {shown}: {message}"


def config_errors_from_validation(
    file: str, exc: pydantic.ValidationError, model: type[pydantic.BaseModel] | None = None
) -> list[ConfigError]:
    """Every validation problem, one ConfigError each. Unknown keys come first: a misspelt key is
    usually why a required one is missing."""
    errors = sorted(exc.errors(), key=lambda e: e.get("type") != "extra_forbidden")
    return [ConfigError(file, _key_path(tuple(e.get("loc", ()))), describe_validation_error(e, model)) for e in errors]


def config_error_from_validation(
    file: str, exc: pydantic.ValidationError, model: type[pydantic.BaseModel] | None = None
) -> ConfigError:
    """The first validation problem as a one-line ConfigError (more are counted)."""
    first, *more = config_errors_from_validation(file, exc, model)
    if not more:
        return first
    return ConfigError(
        first.file, first.key, f"{first.message} (and {len(more)} more problem{'s' if len(more) > 1 else ''})"
    )


def validate_model(file: str, data: Any, model: type[ModelT]) -> ModelT:
    """Validate already-parsed data; errors name ``file``."""
    if data is None:
        raise ConfigError(file, "", "file is empty")
    if not isinstance(data, dict):
        raise ConfigError(file, "", f"expected a mapping of keys at the top level, got {type(data).__name__}")
    try:
        return model.model_validate(data)
    except pydantic.ValidationError as exc:
        raise config_error_from_validation(file, exc, model) from None


def load_yaml_model(path: Path | str, model: type[ModelT]) -> ModelT:
    """Load ``path`` as YAML and validate it into ``model``."""
    path = Path(path)
    return validate_model(str(path), read_yaml(path), model)
