"""`contact.friction: "coulomb"` through the FMU: a scene file that selects it runs under fmpy
and gives the capstan law where the thesis' regularised law, with the scene's small c_v, falls
short (that contrast is tests/engine_transmission.rs); a scene that pairs it with a stepper that
cannot solve it is an error naming the field.
The law itself is docs/engine.md, "Coulomb friction"; the block on an incline is
tests/coulomb_friction.rs."""

import json
import math

import numpy as np

from conftest import ROOT, error_in_child, sine_input, steady_sliding

AMPLITUDE, FREQUENCY, DURATION = 0.02, 1.0, 1.5


def _scene(tmp_path, name, **changes):
    """scenes/ch4_capstan_long_entry.json with c_v = 20 s/m and `changes` ({section: {field: value}})."""
    sc = json.loads((ROOT / "scenes" / "ch4_capstan_long_entry.json").read_text())
    sc["contact"]["c_v"] = 20.0
    for section, fields in changes.items():
        sc.setdefault(section, {}).update(fields)
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(sc))
    return str(path)


def _capstan(res):
    """Mean ln(F_in/F_out) while retracting and while pushing (steady sliding, t > 0.5 s)."""
    t = res["time"]
    mask, v = steady_sliding(t, AMPLITUDE, FREQUENCY)
    ratio = np.log(res["F_in"] / res["F_out"])
    return ratio[mask & (v < 0)].mean(), ratio[mask & (v > 0)].mean()


def test_coulomb_scene_gives_the_capstan_through_the_fmu(unzipdir, tmp_path):
    """With c_v = 20 s/m the regularised law falls 4.3 % short of μθ on this scene
    (tests/engine_transmission.rs); the Coulomb law, here selected by the FMU parameter
    `friction`, must not."""
    from fmpy import simulate_fmu

    mu_theta = 0.2 * math.pi / 2.0
    res = simulate_fmu(
        unzipdir,
        stop_time=DURATION,
        output_interval=1e-3,
        input=sine_input(AMPLITUDE, FREQUENCY, DURATION),
        start_values={
            "scene_file": _scene(tmp_path, "regularised"),
            "friction": 2,
            "input_interpolation": 2,
        },
    )
    for name in res.dtype.names:
        assert np.all(np.isfinite(res[name])), name
    retract, push = _capstan(res)
    dev = ((retract - mu_theta) / mu_theta, (-push - mu_theta) / mu_theta)
    print(f"coulomb capstan deviation: retract {dev[0]:+.3%}, push {dev[1]:+.3%}")
    assert all(abs(d) < 0.005 for d in dev), dev


def test_coulomb_with_the_explicit_method_is_an_error_naming_the_field(unzipdir, tmp_path):
    scene = _scene(tmp_path, "explicit", contact={"friction": "coulomb"}, solver={"method": "explicit"})
    out, logs = error_in_child(unzipdir, {"scene_file": scene})
    assert any("contact.friction" in line and "explicit" in line for line in logs), out


def test_the_friction_parameter_selects_coulomb_and_its_checks(unzipdir, tmp_path):
    """The FMU parameter `friction` (Enumeration Friction, coulomb = 2) overrides the scene's law:
    with `quasi_static` forced on it is refused at initialisation, naming both."""
    scene = _scene(tmp_path, "regularised")
    out, logs = error_in_child(unzipdir, {"scene_file": scene, "friction": 2, "quasi_static": 2})
    assert any("contact.friction" in line and "quasi_static" in line for line in logs), out
