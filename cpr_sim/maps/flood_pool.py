"""The flood's levels on a worker pool, without idle workers at the level barriers (:class:`_Pipeline`)."""

from __future__ import annotations

from concurrent.futures import FIRST_COMPLETED, wait

import numpy as np

from ..energy.robot import CprModel
from ..parallel import WorkerPool
from .flood_state import _BACK, NEIGHBOURS, FloodState, StopReason
from .flood_levels import (_Claims, _LevelRules, _Results, _Tasks, _build_tasks, _chunks, _joined, _merge,
                           _min_parallel, _ranges, _select, _signals_held, _slice, _solve_chunk, _subset)


# --------------------------------------------------------------------------- #
# Levels on a pool: the next level's nodes start while a level ends
# --------------------------------------------------------------------------- #
#: the nodes whose level-L outcome a level-(L+1) target's task depends on: itself, its claimants (one step),
#: the nodes behind them (two steps; the Hermite predictor's second point)
_STENCIL = np.array([(0, 0), *NEIGHBOURS, *((2 * di, 2 * dj) for di, dj in NEIGHBOURS)], dtype=np.int64)
#: targets per chunk of the next level's early starts: local workers (a chunk's round trip ~0.12 ms, this
#: process's merge and search for early targets ~1 ms per chunk back) and a Dask cluster's (milliseconds per
#: task); measured in benchmarks/NOTES.md
EARLY_CHUNK = {"local": 24, "dask": 64}


def _bits(x: np.ndarray) -> np.ndarray:
    """The float64 rows of ``x`` as int64 (bitwise comparison: NaN equals NaN, −0 differs from +0)."""
    return np.ascontiguousarray(x, dtype=np.float64).view(np.int64)


def _every(row_ok: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """Per target (``counts`` candidate rows each, in order): are all its rows ``row_ok``?"""
    ok = np.ones(counts.size, bool)
    ok[np.unique(np.repeat(np.arange(counts.size), counts)[~row_ok])] = False
    return ok


def _same_rows(a: _Tasks, ta: np.ndarray, b: _Tasks, tb: np.ndarray) -> np.ndarray:
    """For each pair k: is target ``ta[k]`` of ``a`` bitwise the same task as target ``tb[k]`` of ``b`` (point,
    candidates in order, their states, predictors and negative-eigenvalue counts)?
    (:func:`~cpr_sim.energy.kernels.flood.same_task_rows`)"""
    from ..energy.kernels.flood import same_task_rows

    def fields(t: _Tasks, rows: np.ndarray) -> tuple:
        return (np.ascontiguousarray(t.start, dtype=np.int64),
                *(_bits(x) for x in (t.points, t.cand_points, t.cand_z, t.cand_lam, t.pred_z, t.pred_lam)),
                np.ascontiguousarray(t.cand_n_neg, dtype=np.int64), np.ascontiguousarray(rows, dtype=np.int64))

    return same_task_rows(*fields(a, ta), *fields(b, tb))


def _limits_agree(res: _Results, start: np.ndarray, rows: np.ndarray, used: float, limit: float) -> np.ndarray:
    """For each target ``rows`` of a chunk solved with the jump limit ``used``: would ``limit`` have given the
    same outcome (every jump compared with the limit on the same side of both, :func:`_solve_target`)?"""
    cs = _ranges(start[rows], start[rows + 1])
    pj, cj = res.pred_jump[cs], res.cand_jump[cs]
    with np.errstate(invalid="ignore"):
        bad = (np.isfinite(pj) & ((pj > 2.0 * used) != (pj > 2.0 * limit))) | \
              (np.isfinite(cj) & ((cj > used) != (cj > limit)))
    return _every(~bad, start[rows + 1] - start[rows])


class _Chunk:
    """Targets in the pool: the level they belong to, their tasks and rules, and (once back) their results.
    ``use``: for a chunk of the current level, each target's index in the level."""

    __slots__ = ("level", "tasks", "rules", "use", "results")

    def __init__(self, level: int, tasks: _Tasks, rules: _LevelRules, use: np.ndarray | None) -> None:
        self.level, self.tasks, self.rules, self.use, self.results = level, tasks, rules, use, None


class _Pipeline:
    """The flood's levels on a :class:`~cpr_sim.parallel.WorkerPool`, without idle workers at the level barrier.

    A level is merged into the state part by part as its chunks come back. Once the level-L outcomes of the
    nodes a level-(L+1) target depends on (:data:`_STENCIL`) are merged, the target's task is already what
    level L+1 will build, except for the jump limit (the running median after level L): the target starts
    early, with the current limit. When level L+1 is built, an early result is used only if its task is
    bitwise the one built and every jump it compared with the limit lies on the same side of both limits;
    otherwise the target is solved again. So the map is the level-synchronous one, whatever the timing, and
    the workers have the next level's nodes while this process merges, claims and builds.

    Early targets are sent in chunks of :data:`EARLY_CHUNK` (or fewer when the workers would otherwise run
    out of work, and all at the end of a level). A level merged in part when an interrupt (or a dead worker)
    stops the flood is rolled back (:meth:`rollback`), so a resumed flood repeats it.
    """

    def __init__(self, model: CprModel, state: FloodState, pool: WorkerPool, model_ref, inv_scale: np.ndarray,
                 tangent_failed: set, profile: dict) -> None:
        self.model, self.state, self.pool, self.model_ref = model, state, pool, model_ref
        self.inv_scale, self.tangent_failed, self.profile = inv_scale, tangent_failed, profile
        self.dask = pool.client is not None
        self.chunk_size = EARLY_CHUNK["dask" if self.dask else "local"]
        shape = state.grid.shape
        self.pending = np.zeros(shape, bool)                # targets of the current level not merged yet
        self.level_of = np.full(shape, -1, np.int64)        # the last level a node was a target of
        self.seen = np.zeros(shape, bool)                   # looked at for an early start in the next level
        self.in_pool: dict = {}                             # future -> _Chunk
        self.early: dict[tuple[int, int], tuple[_Chunk, int]] = {}   # next level's early targets -> (chunk, row)
        self.buffer: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []   # early claims not sent yet
        self.buffered = 0
        self.snapshot = None
        self.number = 0
        profile.setdefault("early_targets", 0)
        profile.setdefault("early_used", 0)

    def takes(self, n_targets: int) -> bool:
        """Should the pool solve a level of ``n_targets`` (else this process does)?"""
        return self.pool.ready() and (n_targets >= _min_parallel(self.pool) or bool(self.early))

    # -- the pool -- #
    def _submit(self, chunk: _Chunk) -> None:
        fut = self.pool.submit(_solve_chunk, self.model_ref, chunk.rules, chunk.tasks)
        self.in_pool[fut] = chunk
        self.profile["chunks"] += 1

    def _back(self) -> list[_Chunk]:
        """The chunks that came back (waits for at least one; in slices of 0.5 s, so signals are handled)."""
        if not self.in_pool:
            raise RuntimeError("flood pipeline: a level waits for chunks that were never sent")
        while True:
            done, _ = wait(list(self.in_pool), timeout=0.5, return_when=FIRST_COMPLETED)
            if done:
                break
        out = []
        for fut in done:
            chunk = self.in_pool.pop(fut)
            chunk.results = self.pool.result(fut)
            self.profile["busy_s"] += chunk.results.seconds
            self.profile["parallel_busy_s"] += chunk.results.seconds
            out.append(chunk)
        return out

    def _send_level(self, idx: np.ndarray) -> list[int]:
        """Send the current level's targets ``idx`` (guided chunks of shuffled targets, :func:`_chunks`)."""
        if idx.size == 0:
            return []
        order, bounds = _chunks(idx.size, self.pool.size, self.number, self.dask)
        idx = idx[order]
        sub = _subset(self.tasks, idx)
        for a, b in zip(bounds[:-1].tolist(), bounds[1:].tolist()):
            self._submit(_Chunk(self.number, _slice(sub, a, b), self.rules, idx[a:b]))
        return np.diff(bounds).tolist()

    # -- one level -- #
    def solve_level(self, number: int, claims: _Claims, tasks: _Tasks, rules: _LevelRules, merged: np.ndarray,
                    jumps: list, nxt: list) -> tuple[list[tuple[np.ndarray, _Results]], list[int]]:
        """Solve and merge level ``number`` (its early-started targets reused where they hold); returns its
        [(target indices, results)] (already merged) and the sizes of the chunks it used."""
        tij = claims.tij
        self.snapshot = _snapshot(self.state, claims)
        self.number, self.claims, self.tasks, self.rules = number, claims, tasks, rules
        self.pending[tij[:, 0], tij[:, 1]] = True
        self.level_of[tij[:, 0], tij[:, 1]] = number
        self.seen[:] = False
        parts: list[tuple[np.ndarray, _Results]] = []
        sizes: list[int] = []
        waiting: dict[int, tuple[np.ndarray, np.ndarray]] = {}      # id(early chunk) -> (its rows, level indices)
        covered = np.zeros(tij.shape[0], bool)
        early, self.early = self.early, {}
        by_chunk: dict[int, tuple[_Chunk, list, list]] = {}
        for r, key in enumerate(zip(tij[:, 0].tolist(), tij[:, 1].tolist())):
            hit = early.get(key)
            if hit is not None:
                entry = by_chunk.setdefault(id(hit[0]), (hit[0], [], []))
                entry[1].append(hit[1])
                entry[2].append(r)
        arrived = []
        for chunk, rows, idx in by_chunk.values():
            rows, idx = np.array(rows, np.int64), np.array(idx, np.int64)
            same = _same_rows(tasks, idx, chunk.tasks, rows)
            rows, idx = rows[same], idx[same]
            covered[idx] = True
            sizes.append(int(idx.size))
            if chunk.results is None:
                waiting[id(chunk)] = (rows, idx)
            else:
                arrived.append((chunk, rows, idx))
        sizes += self._send_level(np.flatnonzero(~covered))
        self._merge_arrived(arrived, merged, jumps, nxt, parts, sizes)
        arrived = []
        while not merged.all():
            for chunk in self._back():
                if chunk.level == number and chunk.use is not None:
                    arrived.append((chunk, None, chunk.use))
                elif id(chunk) in waiting:
                    arrived.append((chunk, *waiting.pop(id(chunk))))
                # else: an early chunk of the next level (kept in self.early) or one no level uses
            # merging and looking for early targets costs this process ~1 ms per call: done when the workers
            # are about to run out of queued chunks, or when the level is all back
            level_back = not any(c.level == number and (c.use is not None or id(c) in waiting)
                                 for c in self.in_pool.values())
            if arrived and (level_back or len(self.in_pool) <= self.pool.size):
                self._merge_arrived(arrived, merged, jumps, nxt, parts, sizes)
                arrived = []
        return parts, sizes

    def _merge_arrived(self, arrived: list, merged, jumps, nxt, parts, sizes) -> None:
        """Merge the chunks that came back for this level ((chunk, its rows or None for all, level indices));
        early results that do not hold with this level's limit are sent again. Then start the next level's
        targets this made final."""
        idx_parts, res_parts, again = [], [], []
        for chunk, rows, idx in arrived:
            if rows is None:
                idx_parts.append(idx)
                res_parts.append(chunk.results)
                continue
            agree = _limits_agree(chunk.results, chunk.tasks.start, rows, chunk.rules.limit, self.rules.limit)
            self.profile["early_used"] += int(agree.sum())
            if agree.any():
                idx_parts.append(idx[agree])
                res_parts.append(_select(chunk.results, chunk.tasks.start, rows[agree]))
            again.append(idx[~agree])
        if again:
            sizes += self._send_level(np.concatenate(again))
        if idx_parts:
            idx = np.concatenate(idx_parts)
            res = _joined(res_parts)
            tij = self.claims.tij
            with _signals_held():
                _merge(self.state, self.claims, idx, res, merged, jumps, nxt)
                self.pending[tij[idx, 0], tij[idx, 1]] = False
            parts.append((idx, res))
            self._find_early(tij[idx])
        self._flush(final=bool(merged.all()))

    def _find_early(self, done: np.ndarray) -> None:
        """Queue the next level's targets that the merged targets ``done`` (with those merged before) made
        final, with their claimants: this level's expanded targets, in frontier order (:func:`_claim`)."""
        a = self.state.arrays
        n0, n1 = self.state.grid.shape
        near = (done[:, None, :] + _STENCIL[None, :, :]).reshape(-1, 2)    # a merged node in their stencil
        inside = (near[:, 0] >= 0) & (near[:, 0] < n0) & (near[:, 1] >= 0) & (near[:, 1] < n1)
        lin = np.unique(near[inside, 0] * n1 + near[inside, 1])
        ui, uj = lin // n1, lin % n1
        keep = ~a["solved"][ui, uj] & ~self.seen[ui, uj]
        ui, uj = ui[keep], uj[keep]
        for di, dj in _STENCIL:
            si, sj = ui + di, uj + dj
            ins = (si >= 0) & (si < n0) & (sj >= 0) & (sj < n1)
            ok = ~ins
            ok[ins] = ~self.pending[si[ins], sj[ins]]
            ui, uj = ui[ok], uj[ok]
        if ui.size == 0:
            return
        self.seen[ui, uj] = True
        t_parts, c_parts = [], []
        for k, (di, dj) in enumerate(NEIGHBOURS):
            ci, cj = ui + di, uj + dj
            ins = (ci >= 0) & (ci < n0) & (cj >= 0) & (cj < n1)
            t = np.flatnonzero(ins)
            ci, cj = ci[ins], cj[ins]
            back = int(_BACK[k])
            claim = (self.level_of[ci, cj] == self.number) & a["solved"][ci, cj] & \
                (a["reason"][ci, cj] == StopReason.EXPANDED) & ((a["tried"][ci, cj] >> back) & 1 == 0)
            t_parts.append(t[claim])
            c_parts.append(np.stack([ci[claim], cj[claim], np.full(int(claim.sum()), back)], axis=1))
        t = np.concatenate(t_parts)
        if t.size == 0:
            return
        c = np.concatenate(c_parts).astype(np.int64)
        order = np.lexsort((c[:, 1], c[:, 0], t))                  # per target, its claimants in frontier order
        t, c = t[order], c[order]
        owners, counts = np.unique(t, return_counts=True)
        self.buffer.append((c, counts, np.stack([ui[owners], uj[owners]], axis=1)))
        self.buffered += owners.size

    def _flush(self, final: bool) -> None:
        """Send the queued early targets: in full chunks, or all of them when the workers would otherwise run out
        of work (nothing queued behind the running chunks) or the level is merged."""
        if not self.buffered:
            return
        starving = len(self.in_pool) <= self.pool.size
        if not (final or starving or self.buffered >= self.chunk_size):
            return
        cands = np.concatenate([b[0] for b in self.buffer])
        counts = np.concatenate([b[1] for b in self.buffer])
        tij = np.concatenate([b[2] for b in self.buffer])
        self.buffer, self.buffered = [], 0
        claims = _Claims(cands, np.r_[0, np.cumsum(counts)].astype(np.int64), tij)
        tasks = _build_tasks(self.model, self.state, claims, self.rules, self.inv_scale, self.tangent_failed)
        n = tij.shape[0]
        pieces = max(1, round(n / self.chunk_size))
        bounds = np.linspace(0, n, pieces + 1).round().astype(int).tolist()
        keys = tij.tolist()
        for s, e in zip(bounds[:-1], bounds[1:]):
            chunk = _Chunk(self.number + 1, _slice(tasks, s, e), self.rules, None)
            self._submit(chunk)
            for r, (i, j) in enumerate(keys[s:e]):
                self.early[(i, j)] = (chunk, r)
        self.profile["early_targets"] += n

    # -- ending -- #
    def committed(self) -> None:
        """The current level is merged whole (and its jumps joined the running median)."""
        self.snapshot = None

    def rollback(self, merged: np.ndarray | None) -> None:
        """Undo the merged part of an unfinished level (before its claims are undone) and drop the pool's work."""
        self.close()
        if self.snapshot is not None:
            _restore(self.state, self.snapshot)
            self.snapshot = None
            if merged is not None:
                merged[:] = False

    def close(self) -> None:
        """Drop what is still in the pool (nothing, after the last level)."""
        for fut in self.in_pool:
            fut.cancel()
        self.in_pool.clear()
        self.early.clear()
        self.buffer, self.buffered = [], 0


def _snapshot(state: FloodState, claims: _Claims) -> tuple:
    """What merging a level can change: its targets' rows of every array and the claimants' failed bits."""
    ti, tj = claims.tij[:, 0], claims.tij[:, 1]
    ci, cj = claims.cands[:, 0], claims.cands[:, 1]
    return (ti, tj, {k: v[ti, tj].copy() for k, v in state.arrays.items()}, state.z[ti, tj].copy(),
            state.lam[ti, tj].copy(), state.tangent[ti, tj].copy(), ci, cj, state.arrays["failed"][ci, cj].copy())


def _restore(state: FloodState, snap: tuple) -> None:
    """Put back a :func:`_snapshot` (claimants and targets are different nodes: solved and unsolved ones)."""
    ti, tj, arrays, z, lam, tangent, ci, cj, failed = snap
    for k, v in arrays.items():
        state.arrays[k][ti, tj] = v
    state.z[ti, tj], state.lam[ti, tj], state.tangent[ti, tj] = z, lam, tangent
    state.arrays["failed"][ci, cj] = failed
