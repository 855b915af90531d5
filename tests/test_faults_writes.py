"""Failed writes cost nothing: a full disk, a read-only folder or a kill leaves the old
file whole, says so in words, and keeps a long job's result where the user is told."""

from __future__ import annotations

import pytest
from browser.synthetic import two_strokes
from fault_support import fill_disk, mp4_frame_count, small_disk

from livesketch.cli import main
from livesketch.core.errors import ExportError
from livesketch.io.geometry_npz import save_npz
from livesketch.io.writers import write_animation


@pytest.fixture(autouse=True)
def _qt(qapp):
    return qapp


def test_mp4_export_onto_a_full_disk_fails_and_keeps_the_old_file(tmp_path, capsys):
    with small_disk(tmp_path, 300) as disk:
        anim = two_strokes(n_frames=24)
        save_npz(anim, disk / "anim.npz")
        write_animation(anim, disk / "old.mp4")
        old = (disk / "old.mp4").read_bytes()
        fill_disk(disk, 4096)
        code = main(["export", str(disk / "anim.npz"), str(disk / "old.mp4"), "--overwrite",
                     "--quiet"])
        err = capsys.readouterr().err
        assert code == 2
        assert "disk is full" in err and "wrote" not in capsys.readouterr().out
        assert (disk / "old.mp4").read_bytes() == old
        assert mp4_frame_count(disk / "old.mp4") == 24
        assert sorted(p.name for p in disk.iterdir()) == ["anim.npz", "filler", "old.mp4"]


@pytest.mark.parametrize("ending", [".gif", ".svg", ".json", ".npz"])
def test_every_writer_onto_a_full_disk_keeps_the_old_file(tmp_path, ending):
    with small_disk(tmp_path, 300) as disk:
        anim = two_strokes(n_frames=40)
        old_path = disk / f"old{ending}"
        old_path.write_bytes(b"the old file")
        fill_disk(disk, 2048)
        with pytest.raises(ExportError, match="disk is full"):
            write_animation(anim, old_path)
        assert old_path.read_bytes() == b"the old file"
        assert sorted(p.name for p in disk.iterdir()) == ["filler", old_path.name]


def test_mp4_encoder_that_exits_with_an_error_is_not_success(tmp_path, monkeypatch):
    """Without a real small disk: ffmpeg's non-zero exit alone must fail the export."""
    from livesketch.io.writers import mp4

    old = tmp_path / "old.mp4"
    old.write_bytes(b"old")
    real = mp4.encoder_command

    def failing(*args, **kwargs):  # the encoder runs, then fails writing the trailer
        return [*real(*args, **kwargs)[:-1], "/dev/full"]

    monkeypatch.setattr(mp4, "encoder_command", failing)
    with pytest.raises(ExportError, match="nothing was written"):
        write_animation(two_strokes(n_frames=3), old)
    assert old.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["old.mp4"]
