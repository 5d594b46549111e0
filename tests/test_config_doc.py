"""docs/config.md cannot drift from the schemas: its key tables are the generator's output, and
they cover every key pydantic itself knows of (enumerated independently, from the JSON schema)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pydantic
from conftest import REPO

from robot_idle.app import config_doc

DOC = REPO / "docs" / "config.md"


def _json_schema_keys(schema: dict[str, Any], node: dict[str, Any], prefix: str) -> set[str]:
    """Dotted keys of every property under ``node``, resolving $ref, optionals, unions and maps."""
    if "$ref" in node:
        return _json_schema_keys(schema, schema["$defs"][node["$ref"].rsplit("/", 1)[-1]], prefix)
    keys: set[str] = set()
    for option in node.get("anyOf", []) + node.get("oneOf", []):
        keys |= _json_schema_keys(schema, option, prefix)
    values = node.get("additionalProperties")
    if isinstance(values, dict):
        keys |= _json_schema_keys(schema, values, f"{prefix}<name>.")
    for name, child in node.get("properties", {}).items():
        keys.add(f"{prefix}{name}")
        keys |= _json_schema_keys(schema, child, f"{prefix}{name}.")
    return keys


def _keys_in_doc(text: str, title: str) -> set[str]:
    section = text.split(f"### {title} (", 1)[1].split("\n### ", 1)[0]
    return {line.split("`")[1] for line in section.splitlines() if line.startswith("| `")}


def test_docs_config_md_is_the_generated_text() -> None:
    current = DOC.read_text(encoding="utf-8")
    assert current == config_doc.splice(current, config_doc.render()), (
        "docs/config.md differs from the schemas: run python -m robot_idle.app.config_doc"
    )


def test_every_key_of_every_schema_is_documented() -> None:
    text = DOC.read_text(encoding="utf-8")
    for title, _, model in config_doc.SCHEMAS:
        schema = model.model_json_schema()
        expected = _json_schema_keys(schema, schema, "")
        documented = _keys_in_doc(text, title)
        assert expected - documented == set(), f"{title}: undocumented keys"
        assert documented - expected == set(), f"{title}: documented keys the schema does not have"
    # The sections the hand-written tables used to leave out.
    behaviour = _keys_in_doc(text, "Behaviour settings")
    assert {
        "stand.support_switch_hysteresis_soles",
        "balance.step.swing_pendulum_times",
        "stand.shuffles.enabled",
    } <= behaviour


def test_every_documented_value_shows_its_default_range_and_unit() -> None:
    rows = {row.key: row for row in config_doc.rows(config_doc.BehaviourSettings)}
    rate = rows["loop.rate_hz"]
    assert (rate.default, rate.range, rate.unit) == ("100", "> 0, ≤ 2000", "Hz")
    assert rows["ik.swing_foot.position_weight_per_m"].default == "3000"  # from the enclosing default
    assert rows["sim.imu_acc_noise_m_s2"].unit == "m/s²"
    leaves = [r for r in rows.values() if r.type != "section"]
    assert all(r.description for r in leaves), [r.key for r in leaves if not r.description]


def test_the_check_fails_on_a_stale_document(tmp_path: Path) -> None:
    stale = tmp_path / "config.md"
    text = DOC.read_text(encoding="utf-8")
    stale.write_text("\n".join(line for line in text.splitlines() if not line.startswith("| `stand.")) + "\n")
    assert config_doc.main(["--doc", str(stale), "--check"]) == 1
    assert config_doc.main(["--doc", str(stale)]) == 0  # rewrites it ...
    assert config_doc.main(["--doc", str(stale), "--check"]) == 0  # ... and then it matches
    assert "| `stand.support_switch_hysteresis_soles` |" in stale.read_text()


def test_a_new_field_shows_up(tmp_path: Path) -> None:
    # The renderer reads the schemas: a field added to a model appears without touching the generator.
    class Extra(config_doc.BehaviourSettings):
        extra_gain_per_s: float = pydantic.Field(1.0, ge=0, description="a new knob")

    keys = {row.key: row for row in config_doc.rows(Extra)}
    assert keys["extra_gain_per_s"].unit == "1/s" and keys["extra_gain_per_s"].description == "a new knob"
