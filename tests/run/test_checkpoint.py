"""Tests of coopik.run.checkpoint: the folder lock, the time-batched checkpoints, the resume checks."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest
from tracking_support import hand_built

from coopik.exceptions import ResultsError
from coopik.run.checkpoint import LOCK, ResultWriter, lock_folder, model_hash, open_output
from coopik.run.result_files import METRICS, RUN_FILES, SUMMARY, TRAJECTORY


def _counted(folder) -> int:
    return json.loads((folder / SUMMARY).read_text())["completed"]


def _rows(folder, name) -> int:
    return len((folder / name).read_text().splitlines()) - 1


def test_a_long_interval_checkpoints_only_when_asked_and_the_rows_are_on_disk_at_once(tmp_path):
    full, first = hand_built(4), hand_built(4)  # the same made-up run (seeded)
    first.keep_first(1)
    with ResultWriter(tmp_path, interval=1e9) as writer:
        writer.start(first)
        writer.write_summary(first)
        writer.append(full, 1, 3)
        assert _rows(tmp_path, TRAJECTORY) == _rows(tmp_path, METRICS) == 3 and _counted(tmp_path) == 1
        writer.append(full, 3, 4, final=True)
        assert _counted(tmp_path) == 4 and writer.saved == 4


def test_a_zero_interval_checkpoints_every_chunk(tmp_path):
    result = hand_built(3)
    with ResultWriter(tmp_path, interval=0.0) as writer:
        writer.start(result)
        writer.append(result, 3, 3)  # an empty chunk still checkpoints: the interval has passed
        assert _counted(tmp_path) == 3


def test_finish_cuts_the_result_back_to_the_rows_on_disk_and_says_so_in_the_summary(tmp_path):
    result = hand_built(5)
    with ResultWriter(tmp_path) as writer:
        writer.start(result)  # all five on disk
        writer.saved = 3  # as if the rows of points 3 and 4 were never written
        writer.finish(result, done=True)
    assert result.completed == 3 and _counted(tmp_path) == 3
    assert json.loads((tmp_path / SUMMARY).read_text())["status"] == "partial"


def test_a_second_writer_of_a_locked_folder_is_refused_naming_the_pid_until_the_first_closes(tmp_path):
    first = ResultWriter(tmp_path)
    try:
        with pytest.raises(ResultsError, match=f"pid {os.getpid()}") as err:
            ResultWriter(tmp_path)
        assert err.value.folder == str(tmp_path)
    finally:
        first.close()
    fd = lock_folder(tmp_path)  # free again
    assert fd is not None and (tmp_path / LOCK).is_file()
    os.close(fd)


def test_open_output_refuses_a_folder_holding_a_run_unless_resumed_and_checks_what_it_resumes(tmp_path):
    fresh = hand_built(0)
    fresh.model_hash = {"urdf": "u", "end_effectors": "e", "bounds": "b"}
    hand_built(2).save(tmp_path / "held")
    with pytest.raises(ResultsError, match="holds a saved run already"):
        open_output(tmp_path / "held", fresh, resume=False, overwrite=False)
    writer, result = open_output(tmp_path / "new", fresh, resume=False, overwrite=False)
    writer.close()
    assert result is fresh and all((tmp_path / "new" / name).is_file() for name in RUN_FILES)
    with pytest.raises(ResultsError, match="records no model hash"):  # a hand-built run has none
        open_output(tmp_path / "held", fresh, resume=True, overwrite=False)
    writer, result = open_output(tmp_path / "held", fresh, resume=False, overwrite=True)
    writer.close()
    assert result is fresh and _counted(tmp_path / "held") == 0


def test_the_model_hash_sees_the_urdf_the_end_effectors_and_the_bounds_but_not_comments(youbot_pair):
    import coopik

    digest = model_hash(youbot_pair)
    assert set(digest) == {"urdf", "end_effectors", "bounds"}
    narrower = coopik.CooperativeRobot.load("youbots", ["mm1_tool", "mm2_tool"], bounds={"mm1_base_x": (-1, 1)})
    changed = model_hash(narrower)
    assert changed["urdf"] == digest["urdf"] and changed["bounds"] != digest["bounds"]
    assert model_hash(coopik.CooperativeRobot.load("youbots", ["mm2_tool"]))["end_effectors"] != digest["end_effectors"]
    source = youbot_pair.source
    commented = coopik.model.robot.ModelSource(source.xml.replace("<robot", "<!-- a note -->\n<robot", 1), "x", [])
    assert coopik.run.checkpoint._urdf_digest(commented.xml) == digest["urdf"]
    assert np.isfinite(youbot_pair.bounds[0]).all()


def test_summary_text_reads_back_the_same_summary_with_long_arrays_on_one_line() -> None:
    import json

    from coopik.run.checkpoint import summary_text

    summary = {
        "status": "complete",
        "path": np.random.default_rng(0).normal(size=(20_000, 3)).tolist(),
        "x0": [0.1, 0.2],
        "relative": [[0.0, -0.5, 0.0]],
        "points_missing_tolerance": [3, 4],
        "settings": {"restarts": 8},
    }
    text = summary_text(summary)
    assert json.loads(text) == summary
    assert list(json.loads(text)) == list(summary)  # the keys keep their order
    assert len(text.splitlines()) < 20


def test_a_run_saved_with_a_shipped_models_file_path_resumes_under_its_name(tmp_path) -> None:
    import coopik
    from coopik import paper
    from coopik.model.shipped import youbots_xacro_path

    by_path = coopik.CooperativeRobot.load(str(youbots_xacro_path()), ["mm1_tool", "mm2_tool"])
    by_name = coopik.CooperativeRobot.youbots()
    assert by_path.spec["model"] != by_name.spec["model"]  # how runs of either kind record it
    path = coopik.paths.circular(6)
    out = tmp_path / "run"
    full = coopik.track_path(by_path, path, paper.RELATIVE, paper.x0(1), "lm", progress=False, out=out)
    again = coopik.track_path(by_name, path, paper.RELATIVE, paper.x0(1), "lm", progress=False, out=out, resume=True)
    np.testing.assert_array_equal(again.x, full.x)


def test_a_run_of_another_model_is_still_refused() -> None:
    from coopik.run.checkpoint import _named

    assert _named({"model": "tiago_dual"}) == {"model": "tiago_dual"}
    assert _named({"model": "youbots"}) == {"model": "youbots"}
