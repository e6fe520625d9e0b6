"""Decodes foresight's LCM encodings with lcm-gen's Python classes and re-encodes them.

Arguments: DIR (where lcm-gen wrote package foresight_lcm). Reads lines `TYPE HEX` on
stdin; prints one JSON object per line: the type's fingerprint as lcm-gen computes it, the
decoded fields, and lcm-gen's re-encoding.
"""
import json
import sys

sys.path.insert(0, sys.argv[1])
import foresight_lcm  # noqa: E402


def fields(m):
    if hasattr(m, "__slots__"):
        return {k: fields(getattr(m, k)) for k in m.__slots__}
    if isinstance(m, (list, tuple)):
        return [fields(x) for x in m]
    return m


for line in sys.stdin:
    name, hexed = line.split()
    cls = getattr(foresight_lcm, name)
    m = cls.decode(bytes.fromhex(hexed))
    print(json.dumps({"type": name, "fingerprint": "%016x" % cls._get_hash_recursive([]),
                      "fields": fields(m), "reencoded": m.encode().hex()}), flush=True)
