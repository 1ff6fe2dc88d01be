"""``sim.envs.vector_env(num_envs, workers=2, ...)``: single-robot envs in worker processes, a batch per message.

Gymnasium's ``AsyncVectorEnv`` runs one env per process and pays a pipe round trip, a wake-up and
the per-env info bookkeeping in the main process on every env step; for this env (about 0.4 ms a
step) that overhead ate the second core (docs/gymnasium.md "Speed"). Here each of ``workers``
processes holds a ``gymnasium.vector.SyncVectorEnv`` of its share of the envs, so one message
carries a whole sub-batch and gymnasium's own code does the stepping, the next-step autoreset and
the info batching; the main process only joins the sub-batches. Actions, observations, rewards and
the end flags go through shared memory (the pipe carries a command and the infos, packed as bytes:
pickling a dict of small numpy arrays cost more than the step's own Python). ``main_share=True``:
this process steps the first share itself while the workers step theirs, instead of sleeping (a
process that sleeps comes back to cold caches: its next env step costs ~300 µs more on a busy
machine). Seeds, observations, rewards and infos are those of one ``SyncVectorEnv`` of all the envs
(tested).
"""

from __future__ import annotations

import multiprocessing as mp
import pickle
import traceback
from dataclasses import dataclass
from functools import partial
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, SyncVectorEnv, VectorEnv
from gymnasium.vector.utils import batch_space, create_shared_memory, read_from_shared_memory

from epso.errors import ParameterError
from sim.envs.single import WarehouseEnv

MAX_WORKERS = 64


@dataclass(frozen=True)
class Shared:
    """The buffers main and workers share: actions in, observations and (reward, terminated, truncated) out."""

    obs_space: spaces.Space
    act_space: spaces.Box
    num_envs: int
    obs: Any
    act: Any
    rtt: Any

    @staticmethod
    def create(obs_space: spaces.Space, act_space: spaces.Box, num_envs: int) -> Shared:
        """Fresh buffers for ``num_envs`` envs (inherited by the workers; picklable for spawn)."""
        ctx = mp.get_context()
        return Shared(obs_space, act_space, num_envs, create_shared_memory(obs_space, num_envs, ctx),
                      ctx.RawArray("d", num_envs * int(np.prod(act_space.shape))), ctx.RawArray("d", 3 * num_envs))

    def views(self) -> tuple[Any, np.ndarray, np.ndarray]:
        """Numpy views of the observations (a dict of them for a Dict space), the actions (float64: any float
        action passes exactly, as it would in process) and the (3, num_envs) rewards and end flags."""
        act = np.frombuffer(self.act, dtype=np.float64).reshape(self.num_envs, *self.act_space.shape)
        rtt = np.frombuffer(self.rtt, dtype=np.float64).reshape(3, self.num_envs)
        return read_from_shared_memory(self.obs_space, self.obs, self.num_envs), act, rtt


def _worker(pipe: Any, lo: int, num_envs: int, shared: Shared, kwargs: dict[str, Any]) -> None:
    """A worker process: a SyncVectorEnv of envs ``lo..lo+num_envs``, driven by (command, argument) messages;
    it writes its observations (and after a step its rewards and end flags) into ``shared`` and sends the infos."""
    envs = None
    hi = lo + num_envs
    try:
        envs = SyncVectorEnv([partial(WarehouseEnv, **kwargs) for _ in range(num_envs)])
        obs, act, rtt = shared.views()
        pipe.send(("ok", None))
        while True:
            cmd, arg = pipe.recv()
            if cmd == "step":
                o, rtt[0, lo:hi], rtt[1, lo:hi], rtt[2, lo:hi], info = envs.step(act[lo:hi])
            elif cmd == "reset":
                o, info = envs.reset(seed=arg[0], options=arg[1])
            else:
                break
            _put(obs, o, lo, hi)
            pipe.send_bytes(_pack_infos(info))
    except (KeyboardInterrupt, EOFError):
        pass
    except Exception as e:  # noqa: BLE001 (handed to the main process, which raises it)
        pipe.send_bytes(pickle.dumps(("error", f"{type(e).__name__}: {e}\n{traceback.format_exc()}")))
    finally:
        if envs is not None:
            envs.close()
        pipe.close()


def _put(view: Any, part: Any, lo: int, hi: int) -> None:
    """Copy a sub-batch of observations into rows lo..hi of the shared view (a Dict batch key by key)."""
    if isinstance(view, dict):
        for k in view:
            _put(view[k], part[k], lo, hi)
    else:
        view[lo:hi] = part


def _copy(view: Any) -> Any:
    """The shared observations copied out (the next step overwrites them)."""
    return {k: _copy(v) for k, v in view.items()} if isinstance(view, dict) else view.copy()


def _pack(value: Any) -> Any:
    """A batched info value in a form that pickles fast: a dict recursively, a numeric array as
    (dtype, shape, bytes), an object array as a list."""
    if isinstance(value, dict):
        return {k: _pack(v) for k, v in value.items()}
    if isinstance(value, np.ndarray) and value.dtype != object:
        return (value.dtype.str, value.shape, value.tobytes())
    return list(value)


def _unpack(value: Any) -> Any:
    """The inverse of ``_pack``: writable numpy arrays of the same dtype and shape."""
    if value is None or isinstance(value, dict):  # None: a worker's "ready"
        return value if value is None else {k: _unpack(v) for k, v in value.items()}
    if isinstance(value, tuple):
        return np.frombuffer(value[2], dtype=np.dtype(value[0])).reshape(value[1]).copy()
    out = np.empty(len(value), dtype=object)
    out[:] = value
    return out


def _pack_infos(info: dict[str, Any]) -> bytes:
    """One worker's answer: ("ok", its infos packed)."""
    return pickle.dumps(("ok", _pack(info)), protocol=pickle.HIGHEST_PROTOCOL)


def _join_infos(parts: list[dict[str, Any]], sizes: list[int]) -> dict[str, Any]:
    """One vector info dict from the workers' (each ``key`` an array over its envs, ``_key`` its mask)."""
    if len(parts) == 1:
        return parts[0]
    out: dict[str, Any] = {}
    keys = list(dict.fromkeys(k for p in parts for k in p if not k.startswith("_")))
    for key in keys:
        present = [p for p in parts if key in p]
        if isinstance(present[0][key], dict):
            out[key] = _join_infos([p.get(key, {}) for p in parts], sizes)
            mask_parts = [p.get(f"_{key}", np.zeros(n, bool)) for p, n in zip(parts, sizes, strict=True)]
        else:
            like = present[0][key]
            vals = [p[key] if key in p else np.zeros((n, *like.shape[1:]), like.dtype)
                    for p, n in zip(parts, sizes, strict=True)]
            out[key] = np.concatenate(vals)
            mask_parts = [p[f"_{key}"] if key in p else np.zeros(n, bool) for p, n in zip(parts, sizes, strict=True)]
        out[f"_{key}"] = np.concatenate(mask_parts)
    return out


class FleetVectorEnv(VectorEnv):
    """``num_envs`` copies of epso-sim/Warehouse-v0 (keywords as gym.make's) over ``workers`` processes;
    ``main_share``: this process steps a share too, while the workers step theirs (it would only wait)."""

    def __init__(self, num_envs: int, workers: int = 2, main_share: bool = False, **kwargs: Any) -> None:
        if not 1 <= int(num_envs) <= 100_000:
            raise ParameterError(f"env.num_envs: must be 1..100000 (got {num_envs})")
        if not 1 <= int(workers) <= MAX_WORKERS:
            raise ParameterError(f"env.workers: must be 1..{MAX_WORKERS} (got {workers})")
        probe = WarehouseEnv(**kwargs)  # checks the keywords here, before any process starts
        self.num_envs, self.render_mode = int(num_envs), None
        self.single_observation_space, self.single_action_space = probe.observation_space, probe.action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.metadata = {**probe.metadata, "autoreset_mode": AutoresetMode.NEXT_STEP}
        probe.close()
        n = min(int(workers) + bool(main_share), self.num_envs)
        self.sizes = [self.num_envs // n + (1 if w < self.num_envs % n else 0) for w in range(n)]
        """Envs per stepping process: this process's share first under ``main_share``, then each worker's."""
        self._bounds = np.cumsum([0, *self.sizes])
        self._shared = Shared.create(self.single_observation_space, self.single_action_space, self.num_envs)
        self._obs, self._act, self._rtt = self._shared.views()
        self._local = SyncVectorEnv([partial(WarehouseEnv, **kwargs) for _ in range(self.sizes[0])]) \
            if main_share else None
        self._pipes, self._procs = [], []
        for lo, size in list(zip(self._bounds, self.sizes, strict=False))[int(bool(main_share)):]:
            ours, theirs = mp.Pipe()
            proc = mp.Process(target=_worker, args=(theirs, int(lo), size, self._shared, dict(kwargs)), daemon=True)
            proc.start()
            theirs.close()
            self._pipes.append(ours)
            self._procs.append(proc)
        self._ask(None)

    def _ask(self, messages: list[tuple[str, Any]] | None, local: Any = None) -> list[Any]:
        """Send each worker its message (None: only listen), run ``local()`` (this process's share) meanwhile,
        and return its answer and theirs; a worker's error or death is raised here as a RuntimeError, after
        the others are stopped."""
        try:
            for pipe, msg in zip(self._pipes, messages or [], strict=False):
                pipe.send(msg)
            try:
                mine = [] if local is None else [local()]
            finally:  # the workers' answers are read even when this process's share raised: no stale answer
                answers = [p.recv() for p in self._pipes]
        except (EOFError, BrokenPipeError, ConnectionResetError):  # a worker died without a word (killed, OOM)
            self.close()
            raise RuntimeError("an env worker exited unexpectedly") from None
        for status, value in answers:
            if status == "error":
                self.close()
                raise RuntimeError(f"an env worker failed: {value}")
        return mine + [_unpack(value) for _, value in answers]

    def reset(self, *, seed: int | list[int | None] | None = None,
              options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        """Env i gets ``seed + i`` (or ``seed[i]``), as SyncVectorEnv does; returns (observations, infos)."""
        seeds = [None] * self.num_envs if seed is None else [seed + i for i in range(self.num_envs)] \
            if isinstance(seed, int) else list(seed)
        if len(seeds) != self.num_envs:
            raise ParameterError(f"seed: {len(seeds)} seeds for {self.num_envs} envs")
        b, first = self._bounds, int(self._local is not None)

        def local() -> dict[str, Any]:
            o, info = self._local.reset(seed=seeds[:b[1]], options=options)
            _put(self._obs, o, 0, b[1])
            return info

        parts = self._ask([("reset", (seeds[b[w]:b[w + 1]], options)) for w in range(first, len(self.sizes))],
                          local if first else None)
        return _copy(self._obs), _join_infos(parts, self.sizes)

    def step(self, actions: Any) -> tuple[Any, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """One tick of every env (an ended env resets on its next step, as gymnasium's NEXT_STEP autoreset)."""
        acts = np.asarray(actions)
        self._act[:] = acts.astype(np.float64).reshape(self._act.shape)
        rtt, hi = self._rtt, self.sizes[0]

        def local() -> dict[str, Any]:
            o, rtt[0, :hi], rtt[1, :hi], rtt[2, :hi], info = self._local.step(acts[:hi])
            _put(self._obs, o, 0, hi)
            return info

        parts = self._ask([("step", None)] * len(self._pipes), local if self._local is not None else None)
        infos = _join_infos(parts, self.sizes)
        return _copy(self._obs), rtt[0].copy(), rtt[1] != 0, rtt[2] != 0, infos

    def close_extras(self, **kwargs: Any) -> None:
        """Stop the workers (they close their envs) and wait for them."""
        for pipe in self._pipes:
            try:
                pipe.send(("close", None))
            except (BrokenPipeError, OSError):
                pass
        for proc in self._procs:
            proc.join(timeout=10)
            if proc.is_alive():
                proc.terminate()
        self._pipes, self._procs = [], []
        if self._local is not None:
            self._local.close()
            self._local = None


def vector_env(num_envs: int, workers: int = 2, main_share: bool = False, **kwargs: Any) -> FleetVectorEnv:
    """``num_envs`` single-robot envs in ``workers`` processes (and this one under ``main_share``; keywords
    of docs/gymnasium.md)."""
    return FleetVectorEnv(num_envs, workers, main_share, **kwargs)
