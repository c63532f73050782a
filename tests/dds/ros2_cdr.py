"""CycloneDDS's own CDR of the messages a server test names, for the test
to hold RustDDS's bytes to: reads one JSON object per line on stdin
({"type": "WrenchStamped", "value": {...}}) and prints the serialized
sample (with its 4-byte encapsulation header) as hex, one line each."""

import json
import sys

import ros2_msgs as m


def build(cls, value):
    """The dataclass `cls` filled from the JSON `value`, recursively."""
    import dataclasses
    import typing

    if not dataclasses.is_dataclass(cls):
        return value
    hints = typing.get_type_hints(cls, include_extras=True)
    kwargs = {}
    for field in dataclasses.fields(cls):
        v = value[field.name]
        hint = hints[field.name]
        if isinstance(v, dict):
            kwargs[field.name] = build(hint, v)
        elif isinstance(v, list) and v and isinstance(v[0], dict):
            item = _item_type(hint)
            kwargs[field.name] = [build(item, x) for x in v]
        else:
            kwargs[field.name] = v
    return cls(**kwargs)


def _item_type(hint):
    """The element type of a `sequence[T]` annotation."""
    import typing

    for arg in typing.get_args(hint):
        sub = getattr(arg, "subtype", None)
        if sub is not None:
            return sub
    raise TypeError(f"not a sequence: {hint}")


for line in sys.stdin:
    req = json.loads(line)
    cls = getattr(m, req["type"])
    sample = build(cls, req["value"])
    sys.stdout.write(sample.serialize(use_version_2=False).hex() + "\n")
    sys.stdout.flush()
