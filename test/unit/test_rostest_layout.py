"""The rostests' layout (issue 32): test/rostest/<node or feature>/ holds .test files with their test nodes.
roslaunch and rostest find a file by its name anywhere in the package, so every .test file and every test
node has a name of its own; a .test file's test nodes sit in its folder, and the files it names by path
exist."""

import collections
import glob
import os
import re

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
ROSTEST = os.path.join(ROOT, "test", "rostest")
TESTS = sorted(glob.glob(os.path.join(ROSTEST, "**", "*.test"), recursive=True))


def test_every_rostest_is_in_a_folder_and_every_name_is_unique():
    assert TESTS
    assert not glob.glob(os.path.join(ROSTEST, "*.test")), "a .test file outside the folders by node or feature"
    names = collections.Counter(
        os.path.basename(p) for p in glob.glob(os.path.join(ROSTEST, "**", "*"), recursive=True) if os.path.isfile(p)
    )
    names.update(os.listdir(os.path.join(ROOT, "scripts")))
    assert [n for n, k in names.items() if k > 1] == []


def test_the_test_nodes_are_beside_their_test_and_named_paths_exist():
    for path in TESTS:
        text = open(path).read()
        folder = os.path.dirname(path)
        for node in re.findall(r'<test [^>]*type="([^"]+)"', text):
            assert os.path.isfile(os.path.join(folder, node)), "%s: test node %s not beside it" % (path, node)
        for named in re.findall(r'\$\(find hybrid_sa\)/([^"]+)"', text):
            assert os.path.exists(os.path.join(ROOT, named)), "%s names %s" % (path, named)
