"""Bad input through `importers.load`: a missing file raises FileNotFoundError; anything
else unreadable raises `InputFileError` (a ValueError) with one sentence naming the file
(the CLI turns these into exit code 2 and one line on stderr)."""

import os
import shutil
from pathlib import Path

import pytest

import importers
from illustrator.errors import InputFileError

REPO = Path(__file__).resolve().parents[1]
SAMPLE_STEP = REPO / "samples" / "bracket.step"

# A well-formed STEP file (header, data, end) that holds no shape.
NO_GEOMETRY_STEP = """ISO-10303-21;
HEADER;
FILE_DESCRIPTION(('no geometry'),'2;1');
FILE_NAME('no_geometry.step','2024-01-01T00:00:00',('illustrator'),(''),'','','');
FILE_SCHEMA(('AUTOMOTIVE_DESIGN { 1 0 10303 214 1 1 1 1 }'));
ENDSEC;
DATA;
#1=APPLICATION_CONTEXT('core data for automotive mechanical design processes');
ENDSEC;
END-ISO-10303-21;
"""


def one_sentence(message: str) -> None:
    assert message and "\n" not in message and "Traceback" not in message
    assert len(message) < 300


def fails(path: Path, *words: str) -> str:
    with pytest.raises(InputFileError) as caught:
        importers.load(path)
    assert isinstance(caught.value, ValueError)
    message = str(caught.value)
    one_sentence(message)
    assert path.name in message
    for word in words:
        assert word in message, message
    return message


def test_missing_file(tmp_path):
    path = tmp_path / "missing.step"
    with pytest.raises(FileNotFoundError) as caught:
        importers.load(path)
    one_sentence(str(caught.value))
    assert path.name in str(caught.value)


def test_missing_file_as_string(tmp_path):
    with pytest.raises(FileNotFoundError):
        importers.load(str(tmp_path / "missing.igs"))


@pytest.mark.parametrize("name", ["model.step", "model.iges", "model.brep"])
def test_directory(tmp_path, name):
    path = tmp_path / name
    path.mkdir()
    fails(path, "directory")


@pytest.mark.parametrize("name", ["empty.step", "empty.stp", "empty.iges", "empty.igs", "empty.brep"])
def test_empty_file(tmp_path, name):
    path = tmp_path / name
    path.write_bytes(b"")
    fails(path, "empty")


@pytest.mark.parametrize("name", ["noise.step", "noise.stp", "noise.igs", "noise.brep"])
def test_random_bytes(tmp_path, name, capfd):
    path = tmp_path / name
    path.write_bytes(os.urandom(20000))
    fails(path)
    out, _ = capfd.readouterr()
    assert out == ""  # OCC's readers print nothing on our stdout (it may be JSON)


def test_text_that_is_not_step(tmp_path):
    path = tmp_path / "notes.step"
    path.write_text("this is not a model\n" * 50)
    fails(path, "not a STEP file")


@pytest.mark.parametrize("fraction", [0.5, 0.9])
def test_truncated_step(tmp_path, fraction):
    path = tmp_path / "truncated.step"
    shutil.copy(SAMPLE_STEP, path)
    data = path.read_bytes()
    path.write_bytes(data[: int(len(data) * fraction)])
    fails(path, "truncated")


def test_step_cut_in_the_middle_with_its_end_restored(tmp_path):
    """A file cut in the middle of its DATA section but still closed by END-ISO: OCC
    rejects the broken entity list."""
    data = SAMPLE_STEP.read_bytes()
    path = tmp_path / "spliced.step"
    path.write_bytes(data[: len(data) // 2] + b"\nENDSEC;\nEND-ISO-10303-21;\n")
    fails(path)


def test_step_without_geometry(tmp_path):
    path = tmp_path / "no_geometry.step"
    path.write_text(NO_GEOMETRY_STEP)
    fails(path, "no geometry")


@pytest.mark.parametrize("name", ["model.xyz", "model", "model.stl"])
def test_unknown_suffix(tmp_path, name):
    path = tmp_path / name
    path.write_text("solid x\nendsolid x\n")
    fails(path, "unknown file type")


@pytest.mark.parametrize("thing", [42, None, object(), [1, 2, 3], b"ISO-10303-21;"],
                         ids=["int", "None", "object", "list", "bytes"])
def test_not_a_shape(thing):
    with pytest.raises(InputFileError) as caught:
        importers.load(thing)
    message = str(caught.value)
    one_sentence(message)
    assert type(thing).__name__ in message


def test_empty_shapes():
    cq = pytest.importorskip("cadquery")
    from OCP.TopoDS import TopoDS_Shape

    for empty in (TopoDS_Shape(), cq.Workplane()):
        with pytest.raises(InputFileError) as caught:
            importers.load(empty)
        one_sentence(str(caught.value))
        assert "empty" in str(caught.value)
