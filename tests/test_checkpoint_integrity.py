"""Checkpoint integrity (sdpd.io.checkpoint): damaged files are refused with one line, invalid
particle data are refused from every entry point, a failed write leaves the previous checkpoint,
and the loggers' extras round-trip.

The fault-injection tests flip bytes of a small checkpoint and require, for every damaged copy,
either a CheckpointError or a loaded simulation whose continuation is bit-identical to that of
the undamaged file: never a silently different run, never another exception."""
import errno
import glob
import inspect
import json
import os
import struct
import subprocess
import sys
import textwrap

import h5py
import numpy as np
import pytest

import sdpd
from sdpd.cli import main
from sdpd.errors import StateError
from sdpd.fields import Field
from sdpd.io import read_state, write_state
from sdpd.io.checkpoint import (FORMAT_VERSION, CheckpointError, CheckpointStateError,
                                CheckpointWriteError, _reseal, _seal, load_checkpoint,
                                read_checkpoint_extras, read_checkpoint_info, save_checkpoint)
from sdpd.state import validate_state

STEPS = 4  # steps of every continuation compared

def small_sim(n=(7, 7)):
    """2D, hot, a thin skin (the list is rebuilt within a few steps), one declared field q."""
    st = sdpd.fluid_state("square", n, spacing=1.0, rho0=1.0, kT=1.0, seed=1)
    st.declare_field(Field("q", "scalar", "1", "a test field"), np.linspace(1.0, 2.0, st.N))
    model = sdpd.IsothermalSDPD(sdpd.LucyKernel(rc=3.0, dim=2), sdpd.TaitEOS(rho0=1.0, c0=10.0),
                                eta=1.0, kT=1.0)
    return sdpd.Simulation(st, model, sdpd.VelocityVerlet(dt=0.01, lam=0.65), seed=5, skin=0.1)


def fingerprint(sim):
    """Everything a continuation must reproduce, as JSON-able values."""
    st = sim.state
    arrays = [st.x, st.v, st.image, st.id, st.mass, st.type, sim.f] + [st.extra[k] for k in sorted(st.extra)]
    return [sim.step, sim.time, sim.engine.nlist.n_builds] + [a.tobytes().hex() for a in arrays]


# the same two functions in the subprocesses below
SIM_SOURCE = ("import numpy as np\nimport sdpd\nfrom sdpd.fields import Field\n\n"
              + inspect.getsource(small_sim) + "\n" + inspect.getsource(fingerprint) + "\n")


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    """(path, bytes, fingerprint of the continuation) of a checkpoint of small_sim at step 5."""
    d = tmp_path_factory.mktemp("saved")
    sim = small_sim().run(5)
    path = save_checkpoint(sim, d / "checkpoint.h5")
    ref = fingerprint(load_checkpoint(path).run(STEPS))
    assert fingerprint(sim.run(STEPS)) == ref  # the continuation is the uninterrupted run
    with open(path, "rb") as fh:
        data = fh.read()
    return path, data, ref


def data_regions(path):
    """{dataset: (offset, size)} of the raw data of every non-empty dataset."""
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and obj.id.get_storage_size():
                out[name] = (obj.id.get_offset(), obj.id.get_storage_size())
        f.visititems(visit)
    return out


def user_block(path):
    """The size of the HDF5 user block, which holds the seal (the bytes HDF5 reads follow it)."""
    with h5py.File(path, "r") as f:
        return f.userblock_size


def outcome(path, ref):
    """("refused", message) for a CheckpointError, ("harmless", "") if the continuation is
    bit-identical; anything else fails the test."""
    try:
        read_checkpoint_info(path)  # what the CLI reads first
        sim = load_checkpoint(path)
    except CheckpointError as exc:
        msg = str(exc)
        assert "\n" not in msg and msg.startswith(f"{os.fspath(path)}: "), msg
        return "refused", msg
    assert fingerprint(sim.run(STEPS)) == ref, "a damaged checkpoint gave a different run"
    return "harmless", ""


# ----------------------------------------------------------------------------- damaged files
def test_every_flipped_byte_is_refused_or_harmless(saved, tmp_path):
    path, data, ref = saved
    target = tmp_path / "checkpoint.h5"
    target.write_bytes(data)
    owner = {start + k: name for name, (start, size) in data_regions(path).items() for k in range(size)}
    xor = np.random.default_rng(2024).integers(1, 256, len(data))
    counts = {"refused": 0, "harmless": 0}
    with open(target, "r+b", buffering=0) as fh:
        for off in range(len(data)):
            fh.seek(off)
            fh.write(bytes([data[off] ^ int(xor[off])]))
            try:
                kind, msg = outcome(target, ref)
                if off in owner:  # inside an array: the message names it
                    assert msg == (f"{target}: damaged (checksum of {owner[off]} does not match); "
                                   f"use an earlier checkpoint"), msg
            except BaseException as exc:
                pytest.fail(f"byte {off} of {len(data)} flipped: {type(exc).__name__}: {exc}")
            counts[kind] += 1
            fh.seek(off)
            fh.write(data[off:off + 1])
    assert counts["refused"] == len(data)  # the seal covers every byte, its own padding included
    assert outcome(target, ref)[0] == "harmless"  # restored: the undamaged file loads


def test_overwritten_words_in_every_dataset_are_refused(saved, tmp_path):
    # the fault that was found: 8 bytes overwritten inside an array (state/mass became 1.8e127)
    path, data, ref = saved
    rng = np.random.default_rng(7)
    regions = data_regions(path)
    assert {"state/x", "state/mass", "state/id", "state/extra/q", "simulation/f"} <= set(regions)
    target = tmp_path / "checkpoint.h5"
    for name, (start, size) in regions.items():
        for pos in sorted({0, max(0, size - 8)} | set(rng.integers(0, max(1, size - 8), 4).tolist())):
            b = bytearray(data)
            word = struct.pack("<d", 1.8e127)[: min(8, size - pos)]
            b[start + pos:start + pos + len(word)] = word
            if bytes(b) == data:
                continue
            target.write_bytes(bytes(b))
            for read in (read_checkpoint_info, load_checkpoint):
                with pytest.raises(CheckpointError, match=f"damaged \\(checksum of {name} does not match\\)"):
                    read(target)


def test_truncated_extended_and_foreign_files_are_refused(saved, tmp_path):
    path, data, ref = saved
    t = tmp_path / "c.h5"
    for damaged in (data[: len(data) // 2], data[:5000], data[:600], data[:100], data + b"\0" * 16, b""):
        t.write_bytes(damaged)
        with pytest.raises(CheckpointError) as info:
            read_checkpoint_info(t)
        assert "\n" not in str(info.value)
    # format version 1 (no checksums) is refused with a sentence; so is an unsealed version 2
    for version, match in ((1, "format version 1.*reads version 2"), (FORMAT_VERSION, "damaged")):
        with h5py.File(t, "w") as f:
            f.attrs["format"] = "sdpd-checkpoint"
            f.attrs["format_version"] = version
        with pytest.raises(CheckpointError, match=match):
            load_checkpoint(t)
    with pytest.raises(CheckpointError, match="cannot read"):
        read_checkpoint_info(tmp_path / "missing.h5")


CHILD = SIM_SOURCE + r"""
import json, sys
from sdpd.io.checkpoint import CheckpointError, _seal, load_checkpoint, read_checkpoint_info
path, target, ref_file, offsets_file = sys.argv[1:5]
ref = json.load(open(ref_file))
data = open(path, "rb").read()
offsets = json.load(open(offsets_file))
xor = np.random.default_rng(99).integers(1, 256, len(data))
for off in offsets:
    b = bytearray(data)
    b[off] ^= int(xor[off])
    open(target, "wb").write(_seal(bytes(b)))  # damage behind a valid seal
    print("try", off, flush=True)
    try:
        read_checkpoint_info(target)
        sim = load_checkpoint(target)
    except CheckpointError as exc:
        print("refused", off, json.dumps(str(exc)), flush=True)
        continue
    except BaseException as exc:
        print("other", off, json.dumps(f"{type(exc).__name__}: {exc}"), flush=True)
        continue
    same = fingerprint(sim.run(%d)) == ref
    print("harmless" if same else "different", off, '""', flush=True)
""" % STEPS


def _damage_behind_the_seal(saved, tmp_path, offsets):
    """Run CHILD over ``offsets``; {offset: (outcome, message)}.  HDF5 itself may crash on a
    few structures damaged on purpose and re-sealed (the seal is what keeps real damage away
    from it): the child is then started again after the crashing offset."""
    path, data, ref = saved
    (tmp_path / "ref.json").write_text(json.dumps(ref))
    (tmp_path / "child.py").write_text(CHILD)
    results, todo, crashes = {}, list(offsets), []
    while todo:
        (tmp_path / "offsets.json").write_text(json.dumps(todo))
        p = subprocess.run([sys.executable, str(tmp_path / "child.py"), os.fspath(path),
                            str(tmp_path / "d.h5"), str(tmp_path / "ref.json"),
                            str(tmp_path / "offsets.json")], capture_output=True, text=True, timeout=600,
                           env=dict(os.environ, NUMBA_NUM_THREADS="1"))  # tiny runs: no thread pool
        tried = None
        for line in p.stdout.splitlines():
            kind, off, *msg = line.split(" ", 2)
            if kind == "try":
                tried = int(off)
            else:
                results[int(off)] = (kind, json.loads(msg[0]))
        if p.returncode == 0:
            break
        assert p.returncode < 0 and tried is not None, p.stderr[-2000:]  # a signal, not an error
        crashes.append(tried)
        todo = todo[todo.index(tried) + 1:]
    return results, crashes


def test_damage_behind_a_valid_seal_is_caught_by_the_inner_checksums(saved, tmp_path):
    # the seal re-computed over a damaged file: what is left to catch it are the checksums of
    # every dataset, of the attributes and of the layout, and the wrapped HDF5 errors
    path, data, ref = saved
    regions = data_regions(path)
    rng = np.random.default_rng(11)
    in_data = {start + k: name for name, (start, size) in regions.items()
               for k in {0, size // 2, size - 1}}
    offsets = sorted(set(in_data) | set(rng.integers(user_block(path), len(data), 200).tolist()))
    results, crashes = _damage_behind_the_seal(saved, tmp_path, offsets)
    kinds = {r[0] for r in results.values()}
    assert kinds <= {"refused", "harmless"}, {o: r for o, r in results.items() if r[0] not in ("refused", "harmless")}
    for off, name in in_data.items():
        assert results[off] == ("refused", f"{tmp_path / 'd.h5'}: damaged (checksum of {name} does not "
                                           f"match); use an earlier checkpoint")
    assert len(crashes) <= 3, crashes
    assert sum(r[0] == "refused" for r in results.values()) > len(in_data)


@pytest.mark.slow
def test_every_byte_behind_a_valid_seal(saved, tmp_path):
    path, data, ref = saved
    results, crashes = _damage_behind_the_seal(saved, tmp_path, list(range(user_block(path), len(data))))
    assert {r[0] for r in results.values()} <= {"refused", "harmless"}
    assert len(crashes) <= 0.01 * len(data), crashes


# ----------------------------------------------------------------------------- command line
def test_cli_restart_from_a_damaged_checkpoint_exits_2_with_one_line(tmp_path, capsys):
    out = tmp_path / "D"
    assert main(["run", "smoke", "--out", str(out), "--steps", "4", "-q"]) == 0
    ckpt = out / "checkpoint.h5"
    good = ckpt.read_bytes()
    with h5py.File(ckpt, "r") as f:
        start = f["state/mass"].id.get_offset()
    with open(ckpt, "r+b") as fh:
        fh.seek(start + 8 * 17)
        fh.write(struct.pack("<d", 1.8e127))
    p = subprocess.run([sys.executable, "-m", "sdpd.cli", "run", "--restart", str(ckpt), "--steps", "8"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("sdpd: error: "), p.stderr
    assert lines[0] == (f"sdpd: error: {ckpt}: damaged (checksum of state/mass does not match); "
                        f"use an earlier checkpoint")
    # invalid particle data behind valid checksums: the state validation, exit 2 as well
    ckpt.write_bytes(good)
    with h5py.File(ckpt, "r+") as f:
        m = f["state/mass"]
        pid = int(f["state/id"][17])
        m[17] = -1.0
    _reseal(ckpt)
    capsys.readouterr()
    assert main(["run", "--restart", str(ckpt), "--steps", "8", "-q"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"sdpd: error: {ckpt}: particle id {pid} has mass -1 (masses must be > 0)"]


# ----------------------------------------------------------------------------- invalid states
def _doctor(kind, x, v, ids, mass, types, L, k=17, j=3):
    """Damage particle row ``k`` of the arrays in place as ``kind`` says; returns the message
    fragment expected."""
    if kind == "nan_x":
        x[k, 0] = np.nan
        return "non-finite position"
    if kind == "inf_x":
        x[k, 1] = np.inf
        return "non-finite position"
    if kind == "x_outside_box":
        x[k, 0] = L[0] + 0.5
        return f"has position x = {L[0] + 0.5:g} outside the box"
    if kind == "x_negative":
        x[k, 1] = -0.25
        return "has position y = -0.25 outside the box"
    if kind == "duplicate_id":
        ids[k] = ids[j]
        return f"particle id {int(ids[j])} appears 2 times"
    if kind == "negative_id":
        ids[k] = -4
        return "particle id -4 is negative"
    if kind == "mass_zero":
        mass[k] = 0.0
        return "has mass 0 (masses must be > 0)"
    if kind == "mass_negative":
        mass[k] = -1.0
        return "has mass -1 (masses must be > 0)"
    if kind == "nan_mass":
        mass[k] = np.nan
        return "non-finite mass"
    if kind == "type_out_of_range":
        types[k] = 5
        return "has type index 5, outside the 1 type names"
    if kind == "nan_v":
        v[k, 0] = np.nan
        return "non-finite velocity"
    raise AssertionError(kind)


KINDS = ["nan_x", "inf_x", "x_outside_box", "x_negative", "duplicate_id", "negative_id", "mass_zero",
         "mass_negative", "nan_mass", "type_out_of_range", "nan_v"]


def _arrays():
    st = sdpd.fluid_state("square", (7, 7), spacing=1.0, rho0=1.0, kT=1.0, seed=1)
    return st, st.x.copy(), st.v.copy(), st.id.copy(), st.mass.copy(), st.type.copy()


@pytest.mark.parametrize("kind", KINDS)
def test_state_constructor_refuses(kind):
    st, x, v, ids, mass, types = _arrays()
    expected = _doctor(kind, x, v, ids, mass, types, st.box.L)
    if kind in ("x_outside_box", "x_negative"):  # the constructor wraps positions into the box
        s = sdpd.State(st.box, x, v=v, mass=mass, ids=ids, types=types)
        assert ((s.x >= 0) & (s.x < s.box.L)).all()
        return
    with pytest.raises(StateError, match="^State: ") as info:
        sdpd.State(st.box, x, v=v, mass=mass, ids=ids, types=types)
    assert isinstance(info.value, ValueError) and expected in str(info.value)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("kind", KINDS)
def test_read_state_refuses_a_doctored_file(kind, tmp_path):
    st, *_ = _arrays()
    path = tmp_path / "final_state.npz"
    write_state(path, st)
    with np.load(path, allow_pickle=False) as z:
        d = {k: z[k].copy() for k in z.files}
    expected = _doctor(kind, d["x"], d["v"], d["id"], d["mass"], d["type"], st.box.L)
    np.savez(path, **d)
    with pytest.raises(StateError) as info:
        read_state(path)
    msg = str(info.value)
    assert msg.startswith(f"{path}: ") and expected in msg and "\n" not in msg


@pytest.mark.parametrize("kind", KINDS + ["z_in_2d", "nan_extra", "wrong_shape"])
def test_load_checkpoint_refuses_doctored_particle_data(kind, saved, tmp_path):
    # rewritten with h5py and re-sealed (all checksums recomputed): only the validation can tell
    path, data, ref = saved
    target = tmp_path / "checkpoint.h5"
    target.write_bytes(data)
    with h5py.File(target, "r+") as f:
        g = f["state"]
        arrays = {k: g[k][()] for k in ("x", "v", "id", "mass", "type")}
        k = 17
        pid = int(arrays["id"][k])
        if kind == "z_in_2d":
            arrays["x"][k, 2] = 0.5
            expected = f"particle id {pid} has z = 0.5 in a 2D box"
        elif kind == "nan_extra":
            q = g["extra/q"][()]
            q[k] = np.nan
            g["extra/q"][...] = q
            expected = f"particle id {pid} has a non-finite q"
        elif kind == "wrong_shape":
            del g["mass"]
            g["mass"] = arrays.pop("mass")[:-1]
            expected = "mass has shape (48,), expected (49,)"
        else:
            expected = _doctor(kind, arrays["x"], arrays["v"], arrays["id"], arrays["mass"], arrays["type"],
                               np.asarray(g["box"][()].tolist() + [1.0]), k=k)
        for name, a in arrays.items():
            g[name][...] = a
    _reseal(target)
    info = read_checkpoint_info(target)  # the checksums are valid ...
    assert info["format_version"] == FORMAT_VERSION
    with pytest.raises(CheckpointStateError) as exc:  # ... the validation refuses
        load_checkpoint(target)
    assert isinstance(exc.value, StateError) and isinstance(exc.value, CheckpointError)
    msg = str(exc.value)
    assert msg.startswith(f"{target}: ") and expected in msg and "\n" not in msg


def test_validate_state_passes_valid_states_and_wrap_is_exact_at_the_edges():
    st, *_ = _arrays()
    validate_state(st, "x")
    box = sdpd.Box([3.0, 2.0])
    x = np.array([[-1e-17, 2.0 - 1e-16, 0.0], [3.0, -2.0, 0.0], [6.5, 1.0, 0.0]])
    s = sdpd.State(box, x[:, :2])
    assert ((s.x[:, :2] >= 0) & (s.x[:, :2] < box.L[:2])).all()
    assert np.array_equal(s.image[:, 2], [0, 0, 0])
    assert np.allclose(s.x + s.image * box.L, x, atol=1e-15)
    validate_state(s, "wrapped")


# ----------------------------------------------------------------------------- failed writes
def test_full_disk_raises_checkpoint_write_error_and_keeps_the_previous_checkpoint(tmp_path):
    script = SIM_SOURCE + textwrap.dedent("""
        import json, os, resource, signal, sys
        from sdpd.io.checkpoint import CheckpointWriteError, save_checkpoint
        small, big = small_sim().run(2), small_sim((40, 40)).run(1)
        path = os.path.join(sys.argv[1], "checkpoint.h5")
        save_checkpoint(small, path)
        limit = os.path.getsize(path) + 4096  # room for this checkpoint, not for a larger one
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # writes past the limit fail with EFBIG
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
        save_checkpoint(small.run(1), path)  # step 3, below the limit
        try:
            save_checkpoint(big, path)
        except CheckpointWriteError as exc:
            print(json.dumps({"message": str(exc), "errno": exc.errno, "oserror": isinstance(exc, OSError)}))
            sys.exit(0)
        sys.exit(1)
    """)
    (tmp_path / "full.py").write_text(script)
    p = subprocess.run([sys.executable, str(tmp_path / "full.py"), str(tmp_path)], capture_output=True,
                       text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    res = json.loads(p.stdout.strip().splitlines()[-1])
    ckpt = tmp_path / "checkpoint.h5"
    assert res == {"message": f"cannot write checkpoint {ckpt}: File too large", "errno": errno.EFBIG,
                   "oserror": True}
    assert not glob.glob(str(tmp_path / ".checkpoint.h5.tmp-*"))
    assert read_checkpoint_info(ckpt)["step"] == 3  # the previous one, verified
    assert load_checkpoint(ckpt).state.N == 49


@pytest.mark.skipif(os.geteuid() == 0, reason="root ignores permission bits")
def test_read_only_folder(saved, tmp_path):
    sim = load_checkpoint(saved[0])
    d = tmp_path / "ro"
    d.mkdir()
    save_checkpoint(sim, d / "checkpoint.h5")
    os.chmod(d, 0o500)
    try:
        with pytest.raises(CheckpointWriteError, match="cannot write checkpoint .*: Permission denied"):
            save_checkpoint(sim.run(1), d / "checkpoint.h5")
    finally:
        os.chmod(d, 0o700)
    assert read_checkpoint_info(d / "checkpoint.h5")["step"] == 5
    assert not glob.glob(str(d / ".checkpoint.h5.tmp-*"))


class _FailingFile:
    """A file object that writes half of the data, then fails as a full disk does."""

    def __init__(self, fh):
        self.fh = fh

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.fh.close()

    def write(self, data):
        self.fh.write(bytes(data[: len(data) // 2]))
        self.fh.flush()
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    def __getattr__(self, name):
        return getattr(self.fh, name)


@pytest.mark.parametrize("where", ["open", "write", "replace"])
def test_failed_writes_leave_no_temporary_and_the_previous_checkpoint(where, saved, tmp_path, monkeypatch):
    sim = load_checkpoint(saved[0])
    target = tmp_path / "checkpoint.h5"
    save_checkpoint(sim, target)
    before = target.read_bytes()
    import sdpd.io.checkpoint as ck
    if where == "open":
        def fake_open(path, mode="r", *a, **k):
            raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), path)
        monkeypatch.setattr(ck, "open", fake_open, raising=False)
        cause = os.strerror(errno.EACCES)
    elif where == "write":
        monkeypatch.setattr(ck, "open", lambda path, mode="r", *a, **k: _FailingFile(open(path, mode, *a, **k)),
                            raising=False)
        cause = os.strerror(errno.ENOSPC)
    else:
        def fake_replace(src, dst):
            raise OSError(errno.EROFS, os.strerror(errno.EROFS))
        monkeypatch.setattr(ck.os, "replace", fake_replace)
        cause = os.strerror(errno.EROFS)
    with pytest.raises(CheckpointWriteError) as info:
        save_checkpoint(sim.run(1), target)
    monkeypatch.undo()
    assert str(info.value) == f"cannot write checkpoint {target}: {cause}"
    assert info.value.filename == os.fspath(target) and isinstance(info.value, OSError)
    assert not glob.glob(str(tmp_path / ".checkpoint.h5.tmp-*"))
    assert target.read_bytes() == before and read_checkpoint_info(target)["step"] == 5


def test_cli_maps_a_checkpoint_write_error_to_one_line(monkeypatch, capsys):
    import sdpd.cli as cli

    def failing(args):
        raise CheckpointWriteError("cannot write checkpoint D/checkpoint.h5: No space left on device",
                                   errno.ENOSPC, "No space left on device", "D/checkpoint.h5")
    monkeypatch.setattr(cli.SUBCOMMANDS["cases"], "command", failing)
    assert main(["cases"]) == 1  # as a run whose output fails
    assert capsys.readouterr().err == ("sdpd: error: cannot write checkpoint D/checkpoint.h5: "
                                       "No space left on device\n")


# ----------------------------------------------------------------------------- extras
def test_extras_round_trip_and_are_checksummed(saved, tmp_path):
    path, data, ref = saved
    sim = load_checkpoint(path)
    extras = {"profile": {"sum": np.linspace(0.0, 1.0, 30).reshape(10, 3), "count": np.arange(10, dtype=np.int64),
                          "samples": np.array(7, dtype=np.int64)},
              "wall_lo": {"impulse": np.array([1e-300, -2.5, np.pi]), "flags": np.array([True, False])},
              "empty": {}}
    target = tmp_path / "checkpoint.h5"
    save_checkpoint(sim, target, extras=extras)
    back = read_checkpoint_extras(target)
    assert set(back) == set(extras)
    for name, dct in extras.items():
        assert set(back[name]) == set(dct)
        for key, a in dct.items():
            b = back[name][key]
            assert b.dtype == a.dtype and b.shape == a.shape and np.array_equal(a, b), (name, key)
    assert fingerprint(load_checkpoint(target).run(STEPS)) == ref  # extras change nothing else
    assert read_checkpoint_extras(path) == {}
    # damaged behind a valid seal: the extras' own checksum
    with h5py.File(target, "r") as f:
        off = f["extras/profile/sum"].id.get_offset()
    b = bytearray(target.read_bytes())
    b[off + 5] ^= 0x10
    target.write_bytes(_seal(bytes(b)))
    with pytest.raises(CheckpointError, match="checksum of extras/profile/sum does not match"):
        read_checkpoint_extras(target)
    for bad, exc in (({"a/b": {}}, ValueError), ({"a": {"": np.zeros(2)}}, ValueError),
                     ({"a": {"k": np.array(["x"], dtype=object)}}, TypeError), ({"a": np.zeros(2)}, TypeError)):
        with pytest.raises(exc):
            save_checkpoint(sim, tmp_path / "bad.h5", extras=bad)
    assert not (tmp_path / "bad.h5").exists()
