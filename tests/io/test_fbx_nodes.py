"""FBX nodes as joints (viewer/io/fbx_nodes.py): names made unique with reader_common.unique_names."""

from tests.io.fbx_ascii import fbx74
from viewer.io import load


def test_repeated_names_and_a_name_like_a_suffix_stay_distinct(tmp_path):
    # counting repeats per name gave a, a.2, a.2: two joints of one name
    nodes = [{"id": 10 + k, "name": name, "props": {"Lcl Translation": [k, 0, 0]}}
             for k, name in enumerate(["a", "a", "a.2"])]
    path = tmp_path / "names.fbx"
    path.write_text(fbx74(nodes))
    names = load(path).skeleton.names
    assert names == ("a", "a.2", "a.2.2")  # the second a took a.2 first: the file's a.2 is a.2.2
