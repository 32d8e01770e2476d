"""The datasheet of every preset: every figure and number present."""

import re
from html.parser import HTMLParser

import pytest

from stickslip.cli import main
from stickslip.config import load_preset, preset_names
from stickslip.structure.lumped import LumpedStructure

# The datasheet's admittance is the one-branch BVD of a lumped chain (Table 3.1); a modal preset
# (US-SPA) has one motional branch per mode and no datasheet yet.
LUMPED_PRESETS = [name for name in preset_names()
                  if isinstance(load_preset(name).structure, LumpedStructure)]


class Page(HTMLParser):
    def __init__(self):
        super().__init__()
        self.images, self.cells, self._cell = [], [], None

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "img":
            self.images.append(attrs["src"])
        if tag == "td" and attrs.get("class") == "num":
            self._cell = ""

    def handle_data(self, data):
        if self._cell is not None:
            self._cell += data

    def handle_endtag(self, tag):
        if tag == "td" and self._cell is not None:
            self.cells.append(self._cell)
            self._cell = None


@pytest.mark.slow
@pytest.mark.parametrize("name", LUMPED_PRESETS)
def test_datasheet_of_each_preset(tmp_path, capsys, name):
    folder = tmp_path / name
    assert main(["datasheet", "--preset", name, "--out", str(folder), "--quiet",
                 "--workers", "1"]) == 0
    page = Page()
    page.feed((folder / "index.html").read_text())
    assert len(page.images) == 6
    for image in page.images:
        assert (folder / image).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(page.cells) >= 15
    for cell in page.cells:  # every headline number is a number (no "—" for a failed one)
        assert re.fullmatch(r"(< )?-?[\d.]+(e[-+]?\d+)?(, [\d.]+)*", cell), cell


def test_datasheet_never_overwrites(tmp_path, capsys):
    (tmp_path / "frf.png").write_bytes(b"mine")
    code = main(["datasheet", "--preset", "SPA35XS", "--out", str(tmp_path)])
    assert code == 2 and "frf.png exists; pass --overwrite" in capsys.readouterr().err
    assert (tmp_path / "frf.png").read_bytes() == b"mine"


def test_a_modal_preset_is_refused_in_one_line(tmp_path, capsys):
    assert "US-SPA" not in LUMPED_PRESETS
    assert main(["datasheet", "--preset", "US-SPA", "--out", str(tmp_path / "sheet")]) == 2
    assert "needs a lumped structure" in capsys.readouterr().err
