"""A minimal TOML writer for config dicts (the standard library only reads TOML)."""

import json
import math
from typing import Any, Mapping


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        # A JSON string is a valid TOML basic string for the characters configs use.
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if hasattr(v, "item"):  # numpy scalars
        return _value(v.item())
    raise TypeError(f"config value {v!r} of type {type(v).__name__} has no TOML form")


def _key(k: str) -> str:
    ok = k and all(c.isalnum() or c in "_-" for c in k)
    return k if ok else json.dumps(k)


def dumps(d: Mapping[str, Any]) -> str:
    """TOML text of a nested dict: scalars first, then one [table] per sub-dict."""
    lines: list = []

    def table(prefix: str, t: Mapping[str, Any]) -> None:
        subs = []
        for k, v in t.items():
            if not isinstance(k, str):
                raise TypeError(f"config key {k!r} is not a string")
            if isinstance(v, Mapping):
                subs.append((k, v))
            elif v is not None:
                lines.append(f"{_key(k)} = {_value(v)}")
        for k, v in subs:
            name = f"{prefix}.{_key(k)}" if prefix else _key(k)
            lines.append("")
            lines.append(f"[{name}]")
            table(name, v)

    table("", d)
    return "\n".join(lines).lstrip("\n") + "\n"
