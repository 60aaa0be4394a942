"""A minimal TOML writer for config dicts (the standard library only reads TOML)."""

import json
import math
from typing import Any, Mapping


def _value(v: Any, field: str) -> str:
    # numpy scalars (np.float64 is a float subclass whose repr is "np.float64(...)"),
    # found before the Python types so that they are written as plain numbers.
    if type(v).__module__ == "numpy":
        if getattr(v, "ndim", 0) != 0:
            raise TypeError(
                f"config {field} = {v!r}: a numpy array where a config value goes; give a "
                f"number (float(x), x.item()) or, for a list field, a list (x.tolist())"
            )
        v = v.item()
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(int(v))
    if isinstance(v, float):
        v = float(v)
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        # A JSON string is a valid TOML basic string for the characters configs use.
        return json.dumps(str(v), ensure_ascii=False)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x, f"{field}[{k}]") for k, x in enumerate(v)) + "]"
    raise TypeError(f"config {field} = {v!r}: a {type(v).__name__} has no TOML form "
                    "(numbers, strings, booleans, lists and dicts do)")


def _key(k: str) -> str:
    ok = k and all(c.isalnum() or c in "_-" for c in k)
    return k if ok else json.dumps(k)


def dumps(d: Mapping[str, Any]) -> str:
    """TOML text of a nested dict: scalars first, then one [table] per sub-dict. Values
    may be numpy scalars; numpy arrays are refused with the field named."""
    if not isinstance(d, Mapping):
        raise TypeError(f"config must be a dict of TOML tables, got {type(d).__name__}")
    lines: list = []

    def table(prefix: str, t: Mapping[str, Any]) -> None:
        subs = []
        for k, v in t.items():
            if not isinstance(k, str):
                raise TypeError(f"config key {k!r} (in [{prefix or 'top level'}]) is not a string")
            field = f"{prefix}.{k}" if prefix else k
            if isinstance(v, Mapping):
                subs.append((k, v))
            elif v is not None:
                lines.append(f"{_key(k)} = {_value(v, field)}")
        for k, v in subs:
            name = f"{prefix}.{_key(k)}" if prefix else _key(k)
            lines.append("")
            lines.append(f"[{name}]")
            table(name, v)

    table("", d)
    return "\n".join(lines).lstrip("\n") + "\n"
