"""Set-up helpers shared by several test modules (imported as ``from _helpers import ...``;
pytest puts tests/ on sys.path)."""
import numpy as np


def tiny_case(steps, seed=3, title=None, threads=None, output=None):
    """TOML text of a tiny 3D case that builds and runs in a second or two: an sc lattice with
    n = 7 cells per axis (343 particles), eta = 1.0, kT = 0.01, dt = 0.01, ``steps`` steps;
    ``output``: the [output] table as {key: value} (omitted when None)."""
    lines = []
    if title is not None:
        lines.append(f'title = "{title}"')
    lines.append(f"seed = {seed}")
    if threads is not None:
        lines.append(f"threads = {threads}")
    lines += ["[system]", 'lattice = "sc"', "n = 7", "[model]", "eta = 1.0", "kT = 0.01",
              "[integrator]", "dt = 0.01", f"steps = {steps}"]
    if output is not None:
        lines.append("[output]")
        lines += [f"{key} = {value}" for key, value in output.items()]
    return "\n".join(lines) + "\n"


def pair_geometry(state, i, rc):
    """Brute-force neighbours of particle ``i`` within ``rc`` (minimum image, ``i`` itself left
    out): the mask over all particles, the distances r_ij of the masked ones and their unit
    vectors e_ij = (x_i - x_j) / r_ij.  For the O(N^2) reference forces of the tests."""
    d = state.box.minimum_image(state.x[i] - state.x)
    r = np.sqrt((d * d).sum(1))
    m = (r < rc) & (r > 0)
    return m, r[m], d[m] / r[m, None]
