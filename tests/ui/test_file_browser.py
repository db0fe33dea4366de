"""The in-window file browser (ui.file_browser): Ctrl+O where no native dialog exists,
the extension filter, folders first, recent folders; the window's UI in process."""

from __future__ import annotations

from tests.xwindow import BUNDLED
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


def test_ctrl_o_without_a_native_dialog_browses_and_opens(gui, monkeypatch, tmp_path):
    """The window's UI in process (once a window test): Ctrl+O, the path typed, a file picked, Open."""
    from imgui_bundle import imgui

    from tests.ui.inprocess_app import HeadlessUi, windowless_app
    from viewer.io import load
    from viewer.playback.state import AnimState
    from viewer.ui import layout

    monkeypatch.setattr("viewer.ui.files.native_dialog_available", lambda: False)
    folder = _tree(tmp_path)
    app = windowless_app(monkeypatch, tmp_path, load(BUNDLED), AnimState(playing=False))
    app.session.opened.clear()
    app.session.opened.append(lambda model: None)  # the window would make a renderer for it
    ui = HeadlessUi(app.session, app)
    key = imgui.Key

    def click(name):
        x0, y0, x1, y1 = layout._rects[name]
        ui.click((x0 + x1) / 2, (y0 + y1) / 2)

    try:
        ui.frame()
        io = imgui.get_io()
        for m in (key.left_ctrl, key.mod_ctrl):
            io.add_key_event(m, True)
        ui.frame()
        ui.frame(keys=(key.o,))
        for m in (key.mod_ctrl, key.left_ctrl):
            io.add_key_event(m, False)
        ui.frame()
        ui.frame()
        assert "browser path" in layout._rects
        assert "browser entry skater.glb" in layout._rects  # it starts in the open model's folder
        for name in [k for k in layout._rects if k.startswith("browser entry")]:
            del layout._rects[name]  # only what the next folder lists
        click("browser path")
        ui.frame(keys=(key.mod_ctrl, key.left_ctrl, key.a))
        ui.frame(text=str(folder))
        ui.frame(keys=(key.enter,))
        ui.frame()
        shown = [k for k in layout._rects if k.startswith("browser entry")]
        assert "browser entry twist.glb" in shown
        assert "browser entry notes.txt" not in shown and "browser entry sub/" in shown
        click("browser entry twist.glb")  # select, then Open
        click("browser Open")
        assert app.session.snapshot()["model"] == str(folder / "twist.glb")
    finally:
        ui.close()
