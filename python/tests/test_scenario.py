"""`Scenario`: keys as attributes, the loader's checks on every set."""

import math
import pickle

import pytest

import compliance_display as cd

# One case per class of bad value the loader refuses: (attribute, value, dotted key named).
BAD = [
    ("plant_mass_kg", -0.3, "plant.mass_kg"),  # negative
    ("plant_mass_kg", 0.0, "plant.mass_kg"),  # zero where positive
    ("plant_mass_kg", math.nan, "plant.mass_kg"),  # NaN
    ("geometry_stroke_mm", math.inf, "geometry.stroke_mm"),  # infinite
    ("sensors_position_noise_um", -1.0, "sensors.position_noise_um"),  # negative where >= 0
    ("control_sample_period_ms", 500.0, "control.sample_period_ms"),  # out of range
    ("sensors_adc_bits", 12.5, "sensors.adc_bits"),  # not an integer
    ("plant_mass_kg", "heavy", "plant.mass_kg"),  # wrong type
    ("plant_mass_kg", None, "plant.mass_kg"),  # not a value at all
    ("duration_s", 1e9, "duration_s"),  # beyond a limit
    ("experiment_settle_s", 500.0, "experiment.settle_s"),  # inconsistent with another key
    ("name", "../escape", "name"),  # not a plain file stem
    ("experiment_displayed_axis", "w", "experiment.displayed_axis"),  # not one of the names
    ("operator_centre_mm", [0.0, 0.0, 500.0], "operator"),  # unreachable pose
    ("plant_mas_kg", 0.3, "plant.mas_kg"),  # unknown key in a known section
    # Issue 29: implausible physical values, the same checks as the CLI's
    # (crates/sim/src/scenario/ranges.rs).
    ("operator_coupling_stiffness_n_per_mm", 640.0, "operator.coupling_stiffness_n_per_mm"),
    ("control_observer_time_constant_ms", 4e-8, "control.observer_time_constant_ms"),
    ("control_reference_poles_rad_per_s", [30.0, 30.0, 30.0, 30.0],
     "control.reference_poles_rad_per_s"),  # too many values
    ("operator_motion_period_s", 0.04, "operator.motion.period_s"),  # aliases
]


@pytest.mark.parametrize("attr,value,key", BAD)
def test_every_bad_value_class_raises_naming_the_key(attr, value, key):
    s = cd.Scenario.load("fig7")
    before = s.to_toml()
    with pytest.raises(ValueError) as info:
        setattr(s, attr, value)
    assert isinstance(info.value, cd.ScenarioError)
    assert info.value.key.startswith(key), (info.value.key, str(info.value))
    assert key in str(info.value)
    assert s.to_toml() == before, "a refused value changed the scenario"


def test_from_toml_names_the_key():
    text = cd.Scenario.load("fig7").to_toml().replace("mass_kg = 0.3", "mass_kg = -1.0", 1)
    with pytest.raises(cd.ScenarioError, match=r"plant\.mass_kg"):
        cd.Scenario.from_toml(text)


def test_unknown_attribute_suggests_the_closest():
    s = cd.Scenario.load("fig7")
    with pytest.raises(AttributeError, match="plant_mass_kg"):
        s.plant_mass_k
    with pytest.raises(AttributeError):
        s.nonsense_key = 1.0


def test_attributes_read_and_set_with_units():
    s = cd.Scenario.load("fig7")
    assert s.name == "fig7" and s.duration_s == 100.0
    assert s.plant_mass_kg == s.get("plant.mass_kg")
    s.control_observer_time_constant_ms = 20.0
    assert s.control_observer_time_constant_ms == 20.0
    s.sensors_adc_bits = 10.0  # an integral float where an integer stands
    assert s.sensors_adc_bits == 10
    s.nominal_mass_kg = 0.25  # an optional key not in the file yet
    assert s.nominal_mass_kg == 0.25 and "nominal.mass_kg" in s.keys()
    assert "plant_mass_kg" in dir(s)
    t = cd.Scenario.from_toml(s.to_toml())
    assert t == s and t.to_toml() == s.to_toml()
    r = s.replace(duration_s=7.0)
    assert r.duration_s == 7.0 and s.duration_s == 100.0
    assert pickle.loads(pickle.dumps(s)) == s


def test_load_errors():
    with pytest.raises(cd.ScenarioError, match="no built-in"):
        cd.Scenario.load("no-such-scenario")
    assert set(cd.Scenario.built_ins()) >= {"fig7", "fig8", "free"}
    for name in cd.Scenario.built_ins():
        assert cd.Scenario.load(name).name == name
