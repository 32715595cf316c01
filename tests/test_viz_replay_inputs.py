"""What ``gaitdyn replay`` accepts: a trajectory .npz checked before it is read, and clear refusals."""

import io
import struct
import tracemalloc
import zipfile
import zlib

import numpy as np
import pytest
from conftest import compass_swing
from numpy.lib import format as npy

from gaitdyn.cli import main
from gaitdyn.errors import FileFormatError
from gaitdyn.trajectory import MAX_NPZ_BYTES, Trajectory

EXPECTED_KINDS = ("trajectory .npz", "gaitdyn moments", "passive --steps", "result folder")



_CHUNK = 1 << 24


def _deflated(head: bytes, zeros: int):
    """Raw deflate of ``head`` then ``zeros`` zero bytes, and its CRC-32, without compressing them all.

    Each piece is deflated by a fresh compressor and ended by a full flush, so the pieces do not
    refer to one another and can be repeated: one 16 MiB block of zeros serves for all of them.
    """
    def piece(data):
        c = zlib.compressobj(9, zlib.DEFLATED, -15)
        return c.compress(data) + c.flush(zlib.Z_FULL_FLUSH)

    full, rest = divmod(zeros, _CHUNK)
    block, chunk = piece(bytes(_CHUNK)), bytes(_CHUNK)
    crc = zlib.crc32(head)
    for _ in range(full):
        crc = zlib.crc32(chunk, crc)
    crc = zlib.crc32(bytes(rest), crc)
    data = piece(head) + block * full + piece(bytes(rest)) + zlib.compressobj(9, zlib.DEFLATED, -15).flush()
    return data, crc, len(head) + zeros


def _zip(path, members):
    """A zip (deflate, no zip64: every size below 4 GiB) of ``{name: (head, zeros)}``."""
    out, central = bytearray(), bytearray()
    for name, (head, zeros) in members.items():
        data, crc, size = _deflated(head, zeros)
        fields = (20, 0, 8, 0, 0x21, crc, len(data), size, len(name), 0)
        central += struct.pack("<IHHHHHHIIIHHHHHII", 0x02014B50, 20, *fields, 0, 0, 0, 0, len(out)) + name.encode()
        out += struct.pack("<IHHHHHIIIHH", 0x04034B50, *fields) + name.encode() + data
    end = struct.pack("<IHHHHIIH", 0x06054B50, 0, 0, len(members), len(members), len(central), len(out), 0)
    path.write_bytes(bytes(out + central + end))
    return path


def _npy_head(shape) -> bytes:
    buf = io.BytesIO()
    npy.write_array_header_1_0(buf, {"descr": "<f8", "fortran_order": False, "shape": shape})
    return buf.getvalue()


def _bomb(path, q_shape, q_bytes=None):
    """A trajectory-shaped zip whose ``q`` declares ``q_shape`` and holds ``q_bytes`` zeros (default: all)."""
    urdf = io.BytesIO()
    npy.write_array(urdf, np.array("<robot name='x'/>"))
    members = {"urdf.npy": (urdf.getvalue(), 0), "time.npy": (_npy_head((2,)), 16),
               "q.npy": (_npy_head(q_shape), int(np.prod(q_shape)) * 8 if q_bytes is None else q_bytes)}
    return _zip(path, members)


def _peak_mib(fn):
    tracemalloc.start()
    try:
        with pytest.raises(FileFormatError) as info:
            fn()
        return tracemalloc.get_traced_memory()[1] / 2**20, str(info.value)
    finally:
        tracemalloc.stop()


def test_zip_bomb_refused_unread(tmp_path):
    rows = (MAX_NPZ_BYTES + (256 << 20)) // (8 * 1000)  # 1.25 GiB of zeros in q
    bomb = _bomb(tmp_path / "bomb.npz", (rows, 1000))
    assert bomb.stat().st_size < 5 * 2**20  # a few MB on disk
    peak, message = _peak_mib(lambda: Trajectory.load(bomb))
    assert peak < 200, f"{peak:.0f} MiB allocated"
    assert "would inflate to 1280 MiB" in message and "refused unread" in message
    with zipfile.ZipFile(bomb) as z:  # a real bomb: it does inflate to what it says
        assert z.getinfo("q.npy").file_size > MAX_NPZ_BYTES
        with z.open("q.npy") as fh:
            fh.read(1 << 20)


def test_header_claiming_more_than_the_archive_holds_refused_unread(tmp_path):
    """The directory says a few bytes; the .npy header says 80 GB: numpy would allocate those first."""
    liar = _bomb(tmp_path / "liar.npz", (10**9, 10), q_bytes=64)
    peak, message = _peak_mib(lambda: Trajectory.load(liar))
    assert peak < 200, f"{peak:.0f} MiB allocated"
    assert "'q' claims" in message and "crafted" in message


def test_object_arrays_refused_never_unpickled(tmp_path):
    path = tmp_path / "pickled.npz"
    np.savez(path, urdf=np.array([{"a": 1}], dtype=object), time=np.zeros(2), q=np.zeros((2, 2)))
    with pytest.raises(FileFormatError, match="Python objects"):
        Trajectory.load(path)


def test_a_real_trajectory_still_loads(tmp_path):
    walk = compass_swing(duration=1.0, rate=50.0)
    walk.save(tmp_path / "t.npz")
    back = Trajectory.load(tmp_path / "t.npz")
    np.testing.assert_array_equal(back.q, walk.q)


def _one_line_naming_the_kinds(capsys, argv):
    assert main(argv) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    err = captured.err
    assert err.count("\n") == 1, err
    assert "pickle" not in err and "allow_pickle" not in err, err
    for kind in EXPECTED_KINDS:
        assert kind in err, (kind, err)
    return err


@pytest.mark.parametrize("name, content", [
    ("moments.csv", "time_s,knee_r_extension_moment_Nm_per_kg\n0.0,0.1\n0.01,0.2\n"),
    ("notes.txt", "a walk on Tuesday\n"),
    ("trajectory.npz", ""),
])
def test_wrong_files_name_what_replay_reads(tmp_path, capsys, name, content):
    path = tmp_path / name
    path.write_text(content)
    err = _one_line_naming_the_kinds(capsys, ["replay", str(path), "-o", str(tmp_path / "r.html")])
    assert str(path) in err and "is not a trajectory" in err
    assert not (tmp_path / "r.html").exists()


def test_c3d_names_what_replay_reads(tmp_path, capsys):
    from conftest import shared_path

    c3d = shared_path("data", "c3d", "c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d")
    err = _one_line_naming_the_kinds(capsys, ["replay", str(c3d), "-o", str(tmp_path / "r.html")])
    assert "is not a trajectory" in err


def test_folder_without_a_trajectory(tmp_path, capsys):
    err = _one_line_naming_the_kinds(capsys, ["replay", str(tmp_path), "--serve"])
    assert "holds no trajectory.npz" in err


def test_written_message_says_seconds_of_motion(tmp_path, capsys):
    compass_swing(duration=1.0, rate=50.0).save(tmp_path / "trajectory.npz")
    assert main(["replay", str(tmp_path), "-o", str(tmp_path / "r.html"), "--plain"]) == 0
    assert "(1.00 s of motion)" in capsys.readouterr().out
