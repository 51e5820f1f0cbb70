"""Progress reporting of ``sdpd run`` (tqdm bar, status lines or nothing) and the SIGINT/SIGTERM
handling that stops a run at the end of a step.
"""
from __future__ import annotations

import math
import signal
import sys
import time

__all__ = ["Progress", "StopRun", "fmt_time", "install_signals", "restore_signals"]


def fmt_time(s):
    if not math.isfinite(s):
        return "?"
    s = int(round(s))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"


class StopRun(Exception):
    """Raised by the progress callback at the end of a step after Ctrl-C."""


def install_signals(prog):
    """SIGINT (Ctrl-C) and SIGTERM: stop at the end of the current step, where the run writes a
    checkpoint and the final state; a second SIGINT raises KeyboardInterrupt (abort)."""
    import threading
    if threading.current_thread() is not threading.main_thread():
        return None

    def handler(signum, frame):
        name = signal.Signals(signum).name
        if prog.stop_requested and signum == signal.SIGINT:
            raise KeyboardInterrupt
        prog.stop_requested = True
        prog.signal_name = prog.signal_name or name
        print(f"\nsdpd: {name}: stopping at the end of this step and writing a checkpoint"
              + (" (Ctrl-C again to abort)" if signum == signal.SIGINT else ""), file=sys.stderr)

    return {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}


def restore_signals(previous):
    for sig, h in (previous or {}).items():
        signal.signal(sig, h)


class Progress:
    """tqdm bar on a terminal, status lines otherwise (every 10% of the run and at least every
    ``line_seconds``), or nothing when quiet.  Also the place where a Ctrl-C stops the run."""

    line_seconds = 60.0

    def __init__(self, sim, steps, thermo_logger, mode, stream=sys.stdout, checkpoint=None,
                 checkpoint_period=0, log=None):
        self.sim, self.steps, self.logger, self.mode, self.stream = sim, steps, thermo_logger, mode, stream
        self.start_step, self.t0 = sim.step, time.perf_counter()
        self.every = max(1, steps // 10)
        self.stop_requested = False
        self.signal_name = None
        self.checkpoint, self.checkpoint_period, self.log = checkpoint, checkpoint_period, log
        self._last_line = self.t0
        self.bar = None
        self._rows = -1
        if mode == "bar":
            from tqdm import tqdm
            self.bar = tqdm(total=steps, unit="step", file=stream, dynamic_ncols=True,
                            desc="sdpd", smoothing=0.1)

    def _values(self):
        row = self.logger.last if self.logger is not None else None
        if row is None:
            from ..analysis.observables import kinetic_temperature
            out = {"T": kinetic_temperature(self.sim.state)}
        else:
            out = {"T": row["kT"]}
            if "P_total" in row:
                out["P"] = row["P_total"]
        g = self.sim.guards
        if g is not None and g.pairing_warning is not None:  # pairing reported: show its course
            out["paired%"] = 100.0 * g.pairing[1]
        return out

    def __call__(self, sim):
        done = sim.step - self.start_step
        if self.stop_requested:
            raise StopRun
        if self.checkpoint is not None and sim.step % self.checkpoint_period == 0:
            self.checkpoint(sim)  # after the writers acted at this step: nothing is repeated
        if self.log is not None and (done % self.every == 0 or done == self.steps):
            self.log.event(self._line(sim, done))
        if self.mode == "none":
            return
        if self.bar is not None:
            self.bar.update(1)
            rows = self.logger.rows if self.logger is not None else done // self.every
            if rows != self._rows:
                self._rows = rows
                self.bar.set_postfix({k: f"{v:.4g}" for k, v in self._values().items()}, refresh=False)
        elif done % self.every == 0 or done == self.steps or \
                time.perf_counter() - self._last_line >= self.line_seconds:
            self._last_line = time.perf_counter()
            print(self._line(sim, done), file=self.stream, flush=True)

    def _line(self, sim, done):
        el = time.perf_counter() - self.t0
        rate = done / el if el > 0 else math.inf
        eta = (self.steps - done) / rate if rate > 0 else math.inf
        vals = "  ".join(f"{k} = {v:.5g}" for k, v in self._values().items())
        return (f"step {sim.step:>8d}  {100 * done / max(self.steps, 1):5.1f}%  {rate:8.1f} steps/s  "
                f"elapsed {fmt_time(el)}  ETA {fmt_time(eta)}  {vals}")

    def close(self):
        if self.bar is not None:
            self.bar.close()
