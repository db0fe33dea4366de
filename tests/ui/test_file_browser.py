"""The in-window file browser (ui.file_browser): Ctrl+O where no native dialog exists,
the extension filter, folders first, recent folders; driven in a real window."""

from __future__ import annotations

import time

from tests.xwindow import BUNDLED, Viewer, needs_x
from viewer.ui.file_browser import FILTERS, list_folder, recent_folders


def _tree(tmp_path):
    from tests.render.models import twisted_pair

    folder = tmp_path / "models"
    (folder / "sub").mkdir(parents=True)
    twisted_pair(folder / "twist.glb")
    (folder / "notes.txt").write_text("not a model")
    (folder / "Old.X").write_text("xof 0302txt 0032\n")
    (folder / ".hidden.glb").write_bytes(b"")
    return folder


def test_folders_first_then_the_filtered_files(tmp_path):
    folder = _tree(tmp_path)
    assert [e.name for e in list_folder(folder, FILTERS[0][1])] == ["sub", "Old.X", "twist.glb"]
    assert [e.name for e in list_folder(folder, FILTERS[1][1])] == ["sub", "twist.glb"]
    assert [e.name for e in list_folder(folder, ())] == ["sub", "notes.txt", "Old.X", "twist.glb"]
    assert list_folder(tmp_path / "missing", ()) == []
    files = [str(folder / "twist.glb"), str(folder / "Old.X"), str(tmp_path / "gone" / "a.glb")]
    assert recent_folders(files) == [str(folder)]


def test_every_format_the_readers_take_is_a_model_and_has_its_own_filter(tmp_path):
    """FBX and BVH open like glTF and .x (the readers take them), so the browser must show them: under
    Models and each on its own."""
    from viewer.io import SUFFIXES

    folder = _tree(tmp_path)
    (folder / "dance.FBX").write_bytes(b"")
    (folder / "walk.bvh").write_text("HIERARCHY\n")
    assert set(FILTERS[0][1]) == set(SUFFIXES)
    models = ["sub", "dance.FBX", "Old.X", "twist.glb", "walk.bvh"]
    assert [e.name for e in list_folder(folder, FILTERS[0][1])] == models
    alone = {label.split(" (")[0]: suffixes for label, suffixes in FILTERS}
    assert [e.name for e in list_folder(folder, alone["FBX"])] == ["sub", "dance.FBX"]
    assert [e.name for e in list_folder(folder, alone["BVH motion"])] == ["sub", "walk.bvh"]
    for label, suffixes in FILTERS[1:-1]:  # each label names what it lists
        assert all(s in label for s in suffixes)
    assert set().union(*(s for _, s in FILTERS[1:-1])) == set(SUFFIXES)


@needs_x
def test_ctrl_o_without_a_native_dialog_browses_and_opens(display, tmp_path):
    folder = _tree(tmp_path)
    v = Viewer(display, tmp_path, str(BUNDLED), "--paused")
    try:
        v.chord("ctrl", "o")
        v.wait(lambda: "browser path" in v.layout(), 10, "the file browser")
        assert "browser entry skater.glb" in v.layout()  # it starts in the open model's folder
        time.sleep(0.5)  # the modal settles where its layout says before it is clicked
        v.click("browser path")
        time.sleep(0.5)  # the field takes the keyboard on the frame after the click
        v.chord("ctrl", "a")
        v.xdo("type", str(folder))
        v.xdo("key", "Return")
        v.wait(lambda: "browser entry twist.glb" in v.layout(), 10, "the folder's files")
        shown = [k for k in v.layout() if k.startswith("browser entry")]
        assert "browser entry notes.txt" not in shown and "browser entry sub/" in shown
        v.click("browser entry twist.glb")  # select (a double-click opens too, but ImGui times it in frames:
        v.click("browser Open")  # on a loaded machine two clicks can fall a second apart)
        v.wait(lambda: f"opened {folder / 'twist.glb'}" in v.output(), 20, "the model to open")
        assert v.state()["model"] == str(folder / "twist.glb")
        assert v.quit() == 0
    finally:
        v.kill()
