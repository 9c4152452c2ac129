"""offdyn.sweep: the wrapper of `offdyn sweep` (issue 19)."""
import pytest

import offdyn
from conftest import CRANE

needs_sweep = pytest.mark.skipif(not offdyn.has_sweep_command(),
                                 reason="this offdyn has no `sweep` command yet (issue 19, another branch)")


@needs_sweep
def test_sweep_over_the_hoist_speed_gives_one_row_per_value(tmp_path):
    scene = offdyn.load(CRANE)
    table = offdyn.sweep(scene, grid={"v_hook": [0.2, 0.4]}, jobs=2, out=tmp_path / "sweep",
                         channels=["hoist.tension"])
    assert len(table) == 2
    assert (tmp_path / "sweep" / "sweep.csv").is_file()
    # the row of v_hook = 0.4 is the base scene's LC-1: the same peak as a run here
    peak = scene.run()["hoist.tension"].max()
    row = table[table["v_hook"] == 0.4]
    col = next(c for c in table.columns if c.startswith("hoist.tension") and "max" in c)
    assert abs(float(row[col].iloc[0]) - peak) <= 1e-9 * peak


def test_sweep_rejects_a_bad_grid_before_running():
    scene = offdyn.load(CRANE)
    with pytest.raises(ValueError):
        offdyn.sweep(scene, grid={})
    with pytest.raises(ValueError, match="empty"):
        offdyn.sweep(scene, grid={"v_hook": []})
    with pytest.raises(TypeError):
        offdyn.sweep(scene, grid={"v_hook": [object()]})
