"""Integer parameters of every configuration object name ``object.field`` in their errors."""
import pytest

from railnoise_app.config import model_classes
from railnoise_app.models.base import Count

INTEGER_PARAMS = [(key, cls, name) for key, cls in model_classes().items()
                  for name, p in cls.param.objects("existing").items() if isinstance(p, Count)]


def test_the_integer_parameters_are_found():
    names = {f"{k}.{n}" for k, _c, n in INTEGER_PARAMS}
    assert {"wheel_fe.n_max", "vehicle.n_vehicles", "simulation.fit_pole_pairs"} <= names


@pytest.mark.parametrize("key,cls,name", INTEGER_PARAMS, ids=[f"{k}.{n}" for k, _c, n in INTEGER_PARAMS])
def test_out_of_bounds_and_wrong_type_name_the_field(key, cls, name):
    obj = cls()
    lo, hi = cls.param[name].bounds
    for bad in (hi + 1 if hi is not None else None, lo - 1 if lo is not None else None, True, 1.5):
        if bad is None:
            continue
        with pytest.raises(ValueError) as exc:
            setattr(obj, name, bad)
        msg = str(exc.value)
        assert msg.startswith(f"{key}.{name} "), msg
        assert cls.__name__ not in msg.replace(f"{key}.", "")
