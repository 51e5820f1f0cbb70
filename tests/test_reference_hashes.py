"""Final states of the reference runs (``tests/reference_runs.py``) are the recorded ones, bit for bit.

A change of the code that is not meant to change the results must not change a single bit of
them.  The compiled loops allow no reassociation and no fused multiply-adds
(``sdpd.physics.FASTMATH``), so a pass compiled in the running process and one loaded from
numba's cache agree (the digests were recorded with empty caches and are checked with warm
ones).  Another CPU or another numba/LLVM may still vectorise or call its maths library
differently, so the digest is compared only on the CPU that recorded it; elsewhere every float
array is compared with the recorded one to a relative 1e-9 (30 steps of a chaotic system
amplify a last-bit difference to far less), so the test still fails on any real change of the
physics.  A run may list more than one accepted digest (the file's "note" says why).
"""
import json

import numpy as np
import pytest

import reference_runs as ref

with open(ref.HASHES) as _fh:
    RECORD = json.load(_fh)


@pytest.fixture(scope="module")
def states():
    with np.load(ref.STATES) as z:
        return {k: z[k] for k in z.files}


@pytest.mark.parametrize("key", ref.ALL_RUNS)
def test_final_state_is_the_recorded_one(key, states):
    arrays = ref.run(key)
    if ref.cpu_signature() == RECORD["cpu"]:
        assert ref.digest(arrays) in RECORD["hashes"][key]
    else:
        floats = {k: a for k, a in arrays.items() if not k.startswith("file_") and a.dtype.kind == "f"}
        assert floats, key
        for k, a in floats.items():
            assert np.allclose(a, states[f"{key}/{k}"], rtol=1e-9, atol=1e-12, equal_nan=True), f"{key}: {k}"


def test_every_run_is_recorded():
    assert sorted(RECORD["hashes"]) == sorted(ref.ALL_RUNS)


def test_restart_continues_the_uninterrupted_run(states):
    """The smoke case run 30 steps in one go, and 15 + 15 through a checkpoint: the same state."""
    for k in ("x", "v"):
        assert np.array_equal(states[f"case_smoke/{k}"], states[f"case_smoke_restart/{k}"]), k
