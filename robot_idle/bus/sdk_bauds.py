"""The baud rates each vendor SDK's PortHandler opens a port at, and a servo's rate matched to one.

Both SDKs accept only the rates in their ``getCFlagBaud`` list (``setBaudRate`` returns False
for any other), so a hardware file's ``bus.baud_bps`` must be one of them exactly. A servo
rate the SDK does not list is still reachable at the nearest listed rate within the 3 % a
UART tolerates (what ``scan`` and the start-up's other-rate probe use).
"""

from __future__ import annotations

from collections.abc import Sequence

from robot_idle.servos.catalogue import Vendor

BAUD_TOLERANCE = 0.03
# The rates each SDK's PortHandler accepts (dynamixel_sdk / scservo_sdk getCFlagBaud).
DYNAMIXEL_SDK_BAUDS = (
    9600,
    19200,
    38400,
    57600,
    115200,
    230400,
    460800,
    500000,
    576000,
    921600,
    1000000,
    1152000,
    2000000,
    2500000,
    3000000,
    3500000,
    4000000,
)
FEETECH_SDK_BAUDS = (4800, 9600, 14400, 19200, 38400, 57600, 115200, 128000, 250000, 500000, 1000000)
SDK_BAUDS: dict[Vendor, tuple[int, ...]] = {Vendor.DYNAMIXEL: DYNAMIXEL_SDK_BAUDS, Vendor.FEETECH: FEETECH_SDK_BAUDS}


def sdk_baud(baud_bps: int, accepted: Sequence[int]) -> int | None:
    """The accepted rate nearest ``baud_bps``, if it is within the UART's tolerance."""
    best = min(accepted, key=lambda b: abs(b - baud_bps))
    return best if abs(best - baud_bps) <= BAUD_TOLERANCE * baud_bps else None
