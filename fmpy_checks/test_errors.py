"""(f) A bad scene file is an error status that fmpy raises, with a log message naming the
problem, never a crash of the host process. Each case runs in a child Python process, so that a
crash fails the test instead of taking pytest down."""

import pytest

from conftest import error_in_child


@pytest.mark.parametrize("case", ["missing", "malformed", "invalid"])
def test_bad_scene_file_is_an_error_not_a_crash(unzipdir, tmp_path, case):
    if case == "missing":
        scene, needle = str(tmp_path / "no_such_scene.json"), "no_such_scene.json"
    elif case == "malformed":
        p = tmp_path / "malformed.json"
        p.write_text('{"wire": {"diameter": 0.5e-3, "lenght": 1.0}}')
        scene, needle = str(p), "lenght"
    else:
        p = tmp_path / "invalid.json"
        p.write_text('{"wire": {"diameter": -0.5e-3, "length": 1.0, "E": 2e11, "G": 7.9e10, "density": 7800}}')
        scene, needle = str(p), "wire.diameter"
    out, logs = error_in_child(unzipdir, {"scene_file": scene})
    assert any(needle in line for line in logs), out
