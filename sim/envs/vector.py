"""``sim.envs.vector_env(num_envs, workers=2, ...)``: single-robot envs in worker processes, a batch per message.

Gymnasium's ``AsyncVectorEnv`` runs one env per process and pays a pipe round trip, a wake-up and
the per-env info bookkeeping in the main process on every env step; for this env (about 0.5 ms a
step) that overhead ate the second core (docs/gymnasium.md "Speed"). Here each of ``workers``
processes holds a ``gymnasium.vector.SyncVectorEnv`` of its share of the envs, so one message
carries a whole sub-batch and gymnasium's own code does the stepping, the next-step autoreset and
the info batching; the main process only splits the actions and joins the sub-batches. Seeds,
observations, rewards and infos are those of one ``SyncVectorEnv`` of all the envs (tested).
"""

from __future__ import annotations

import multiprocessing as mp
import traceback
from functools import partial
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode, SyncVectorEnv, VectorEnv
from gymnasium.vector.utils import batch_space

from epso.errors import ParameterError
from sim.envs.single import WarehouseEnv

MAX_WORKERS = 64


def _worker(pipe: Any, num_envs: int, kwargs: dict[str, Any]) -> None:
    """A worker process: a SyncVectorEnv of ``num_envs`` envs, driven by (command, argument) messages."""
    envs = None
    try:
        envs = SyncVectorEnv([partial(WarehouseEnv, **kwargs) for _ in range(num_envs)])
        pipe.send(("ok", None))
        while True:
            cmd, arg = pipe.recv()
            if cmd == "step":
                pipe.send(("ok", envs.step(arg)))
            elif cmd == "reset":
                pipe.send(("ok", envs.reset(seed=arg[0], options=arg[1])))
            else:
                break
    except (KeyboardInterrupt, EOFError):
        pass
    except Exception as e:  # noqa: BLE001 (handed to the main process, which raises it)
        pipe.send(("error", f"{type(e).__name__}: {e}\n{traceback.format_exc()}"))
    finally:
        if envs is not None:
            envs.close()
        pipe.close()


def _join_infos(parts: list[dict[str, Any]], sizes: list[int]) -> dict[str, Any]:
    """One vector info dict from the workers' (each ``key`` an array over its envs, ``_key`` its mask)."""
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
    """``num_envs`` copies of epso-sim/Warehouse-v0 (keywords as gym.make's) over ``workers`` processes."""

    def __init__(self, num_envs: int, workers: int = 2, **kwargs: Any) -> None:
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
        n = min(int(workers), self.num_envs)
        self.sizes = [self.num_envs // n + (1 if w < self.num_envs % n else 0) for w in range(n)]
        self._bounds = np.cumsum([0, *self.sizes])
        self._pipes, self._procs = [], []
        for size in self.sizes:
            ours, theirs = mp.Pipe()
            proc = mp.Process(target=_worker, args=(theirs, size, dict(kwargs)), daemon=True)
            proc.start()
            theirs.close()
            self._pipes.append(ours)
            self._procs.append(proc)
        self._ask(None)

    def _ask(self, messages: list[tuple[str, Any]] | None) -> list[Any]:
        """Send each worker its message (None: only listen) and return their answers; a worker's error or
        death is raised here as a RuntimeError, after the others are stopped."""
        try:
            for pipe, msg in zip(self._pipes, messages or [], strict=False):
                pipe.send(msg)
            answers = [p.recv() for p in self._pipes]
        except (EOFError, BrokenPipeError, ConnectionResetError):  # a worker died without a word (killed, OOM)
            self.close()
            raise RuntimeError("an env worker exited unexpectedly") from None
        for status, value in answers:
            if status == "error":
                self.close()
                raise RuntimeError(f"an env worker failed: {value}")
        return [value for _, value in answers]

    def reset(self, *, seed: int | list[int | None] | None = None,
              options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        """Env i gets ``seed + i`` (or ``seed[i]``), as SyncVectorEnv does; returns (observations, infos)."""
        seeds = [None] * self.num_envs if seed is None else [seed + i for i in range(self.num_envs)] \
            if isinstance(seed, int) else list(seed)
        if len(seeds) != self.num_envs:
            raise ParameterError(f"seed: {len(seeds)} seeds for {self.num_envs} envs")
        b = self._bounds
        parts = self._ask([("reset", (seeds[b[w]:b[w + 1]], options)) for w in range(len(self.sizes))])
        return _cat([p[0] for p in parts]), _join_infos([p[1] for p in parts], self.sizes)

    def step(self, actions: Any) -> tuple[Any, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """One tick of every env (an ended env resets on its next step, as gymnasium's NEXT_STEP autoreset)."""
        acts, b = np.asarray(actions), self._bounds
        parts = self._ask([("step", acts[b[w]:b[w + 1]]) for w in range(len(self.sizes))])
        obs = _cat([p[0] for p in parts])
        rew, term, trunc = (np.concatenate([p[k] for p in parts]) for k in (1, 2, 3))
        return obs, rew, term, trunc, _join_infos([p[4] for p in parts], self.sizes)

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


def _cat(parts: list[Any]) -> Any:
    """The workers' sub-batches of observations joined along the env axis (a Dict batch key by key)."""
    if isinstance(parts[0], dict):
        return {k: _cat([p[k] for p in parts]) for k in parts[0]}
    return np.concatenate(parts)


def vector_env(num_envs: int, workers: int = 2, **kwargs: Any) -> FleetVectorEnv:
    """``num_envs`` single-robot envs in ``workers`` processes (keywords of docs/gymnasium.md)."""
    return FleetVectorEnv(num_envs, workers, **kwargs)
