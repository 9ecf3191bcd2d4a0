"""Cyclone DDS type support for px4_msgs, built from :data:`fcu.dds.px4_msgs.MSGS`.

:func:`idl_type` returns an ``IdlStruct`` class per px4_msgs type with the agent's DDS type
name ``px4_msgs::msg::dds_::<Type>_``, the ``.msg`` field names, order and fixed array bounds,
and ``@final`` extensibility, so that the XTypes type information Cyclone sends matches what
the ROS 2 rmw sends for px4_msgs. The classes only register the type (discovery, matching);
samples go through :mod:`fcu.dds.cdr` as bytes.
"""

from __future__ import annotations

from functools import cache

from cyclonedds.idl import make_idl_struct
from cyclonedds.idl import types as t

from fcu.dds.px4_msgs import MSGS

_IDL = {
    "bool": bool, "byte": t.uint8, "char": t.uint8, "int8": t.int8, "uint8": t.uint8,
    "int16": t.int16, "uint16": t.uint16, "int32": t.int32, "uint32": t.uint32, "int64": t.int64,
    "uint64": t.uint64, "float32": t.float32, "float64": t.float64,
}


@cache
def idl_type(type_name: str) -> type:
    """The ``IdlStruct`` subclass of px4_msgs type ``type_name`` (KeyError if unknown)."""
    msg = MSGS[type_name]
    annotations = {}
    for name, base, n in msg.fields:
        annotations[name] = t.array[_IDL[base], n] if n else _IDL[base]
    return make_idl_struct(f"{type_name}_", msg.dds_type_name, annotations)
