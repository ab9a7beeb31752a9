"""The robot port: the sensor records the controller reads and the commands it sends.

See :mod:`runtime.port.protocol` for the interface and :mod:`runtime.port.records` for the
records (plain data, stamped with their time).
"""

from runtime.port.protocol import ImageCapture, RobotPort
from runtime.port.records import (
    GripperCommand,
    GripperReading,
    ImuReading,
    JointEncoders,
    RobotCommand,
    SensorReadings,
    WrenchReading,
)

__all__ = [
    "GripperCommand",
    "GripperReading",
    "ImageCapture",
    "ImuReading",
    "JointEncoders",
    "RobotCommand",
    "RobotPort",
    "SensorReadings",
    "WrenchReading",
]
