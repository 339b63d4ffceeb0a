"""Numbers as the exported files write them: exact, and readable by each target's parser."""

from __future__ import annotations

import math

__all__ = ["num", "yaml_num"]


def num(value: float) -> str:
    """The shortest text that reads back as exactly ``value`` (Python, Java, C++, XML).

    Examples
    --------
    >>> num(0.1), num(2.0), num(1e-05), num(-0.0)
    ('0.1', '2.0', '1e-05', '0.0')
    """
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"cannot export the non-finite number {value}")
    return repr(value + 0.0)


def yaml_num(value: float) -> str:
    """``value`` as a YAML float that PyYAML and ROS 2's parameter parser read as a float.

    YAML 1.1 reads ``1e-05`` as a string; a float needs a dot and a signed exponent.

    Examples
    --------
    >>> yaml_num(1e-05), yaml_num(0.25), yaml_num(3e20)
    ('1.0e-05', '0.25', '3.0e+20')
    """
    text = num(value)
    if "e" in text:
        mantissa, exponent = text.split("e")
        if "." not in mantissa:
            mantissa += ".0"
        if exponent[0] not in "+-":
            exponent = "+" + exponent
        text = f"{mantissa}e{exponent}"
    return text
