import pytest

from fcu.params import Parameters, ParamType, UnknownParameter, param_bool, param_float, param_int
from fcu.params.registry import fcu_definitions


def make():
    return Parameters([param_float("B_FLOAT", 1.0, 0.0, 60.0, "s"), param_int("A_INT", 3, 0, 8),
                       param_bool("C_BOOL", True)])


def test_index_order_is_sorted_by_name():
    p = make()
    assert p.names() == ["A_INT", "B_FLOAT", "C_BOOL"]
    assert p.index_of("B_FLOAT") == 1 and p.name_at(2) == "C_BOOL"


def test_set_checks_type_and_range_and_bumps_generation():
    p = make()
    g = p.generation
    assert p.set("B_FLOAT", 2) == 2.0 and isinstance(p["B_FLOAT"], float)
    assert p.generation == g + 1 and p.take_changed() == ["B_FLOAT"]
    with pytest.raises(ValueError):
        p.set("B_FLOAT", 61.0)
    with pytest.raises(ValueError):
        p.set("B_FLOAT", float("nan"))
    with pytest.raises(ValueError):
        p.set("A_INT", 2.5)
    with pytest.raises(ValueError):
        p.set("C_BOOL", 2)
    with pytest.raises(UnknownParameter):
        p.set("NOPE", 1)
    assert p["B_FLOAT"] == 2.0 and p.generation == g + 1


def test_name_length_limit():
    with pytest.raises(ValueError):
        param_int("X" * 17, 0)


def test_all_declared_parameters_load():
    p = Parameters(fcu_definitions())
    assert len(p) > 50
    for name in p.names():
        d = p.definition(name)
        assert d.type in (ParamType.INT32, ParamType.FLOAT)
        d.validate(d.default)
