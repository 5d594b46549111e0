"""Behaviour and tuning settings (configs/behaviour.yaml): loop rate, safety, simulator realism."""

from __future__ import annotations

import importlib.resources
from pathlib import Path

import pydantic

from robot_idle.config.loader import StrictModel, load_yaml_model
from robot_idle.pipeline.control.balance_settings import BalanceSettings
from robot_idle.pipeline.control.stand import StandSettings
from robot_idle.pipeline.control.walk_settings import WalkSettings
from robot_idle.pipeline.feedback import FeedbackSettings
from robot_idle.pipeline.ik.settings import IKSettings


class LoopSettings(StrictModel):
    rate_hz: float = pydantic.Field(100.0, gt=0, le=2000)


class SafetySettings(StrictModel):
    limit_margin_rad: float = pydantic.Field(0.02, ge=0, le=0.3)
    speed_scale: float = pydantic.Field(
        0.9, gt=0, le=1.0, description="fraction of each servo's no-load speed a target may move per tick"
    )


class SimRealism(StrictModel):
    command_latency_ticks: int = pydantic.Field(1, ge=0, le=20)
    velocity_step_rad_s: float = pydantic.Field(0.024, ge=0, le=1.0)
    imu_gyro_noise_rad_s: float = pydantic.Field(0.0, ge=0, le=1.0)
    imu_acc_noise_m_s2: float = pydantic.Field(0.0, ge=0, le=5.0)
    imu_quat_noise_rad: float = pydantic.Field(0.0, ge=0, le=0.2)


class BehaviourSettings(StrictModel):
    loop: LoopSettings = LoopSettings()
    safety: SafetySettings = SafetySettings()
    sim: SimRealism = SimRealism()
    ik: IKSettings = IKSettings()
    feedback: FeedbackSettings = FeedbackSettings()
    stand: StandSettings = StandSettings()
    balance: BalanceSettings = BalanceSettings()
    walk: WalkSettings = WalkSettings()


def default_settings_path() -> Path:
    return Path(str(importlib.resources.files("robot_idle.data.configs") / "behaviour.yaml"))


def load_settings(path: Path | str | None = None) -> BehaviourSettings:
    """Load behaviour settings; ``None`` loads the shipped configs/behaviour.yaml."""
    return load_yaml_model(Path(path) if path is not None else default_settings_path(), BehaviourSettings)
