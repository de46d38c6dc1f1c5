"""The DAG runner behind ``imitate run PIPELINE.toml``.

Nodes run once their upstream nodes are done. Before a node runs, its provenance is computed from
its parameters and the sha256 of its input files (upstream outputs included); when its output
exists with the same ``cache_key`` it is *cached* and not run. Because outputs are
byte-identical for identical inputs, a change reruns exactly the nodes downstream of it whose
inputs really changed. Independent nodes run in parallel worker processes (``jobs``), or on a
Dask cluster (``executor="dask"``); outputs are identical whichever executor ran them, since
every node is the same :func:`pipeline.steps.run_step` call.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import multiprocessing
import os
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from imitate.pipeline.config import Graph, Node, check_sources
from imitate.pipeline.log import LogReader
from imitate.pipeline.steps import (
    extra_outputs,
    normalize_params,
    provenance_for,
    run_step,
)
from imitate.stages.errors import InputError


@dataclass
class NodeResult:
    """What happened to one node: ``ran``, ``cached``, ``failed`` or ``skipped``."""

    node: str
    status: str
    seconds: float = 0.0
    summary: str = ""
    error: BaseException | None = None


def _execute(stage: str, inputs: list[str], output: str, params: dict[str, Any],
             prepared: tuple[Any, dict[str, Any]] | None = None
             ) -> tuple[str, InputError | None]:
    """Run one node (in a worker process or a Dask worker).

    Returns ``(summary, None)``, or ``("", error)`` for bad input: the error is a value, not an
    exception, so executors do not log a traceback for what is the user's input, not a bug.
    """
    try:
        return run_step(stage, inputs, output, params, prepared), None
    except InputError as exc:
        return "", exc


def cached_key(path: Path) -> str | None:
    """The cache_key recorded in an existing output, or None."""
    if not path.is_file():
        return None
    try:
        prov = LogReader(path).provenance
    except InputError:
        return None
    return None if prov is None else prov.cache_key


class _Executor:
    """Local execution: inline for one job, a process pool for more."""

    def __init__(self, jobs: int) -> None:
        self.jobs = max(1, jobs)
        self.pool: cf.ProcessPoolExecutor | None = None
        if self.jobs > 1:
            self.pool = cf.ProcessPoolExecutor(
                max_workers=self.jobs, mp_context=multiprocessing.get_context("spawn")
            )

    @property
    def slots(self) -> int:
        return self.jobs

    def submit(self, fn: Callable[..., Any], *args: Any) -> cf.Future:
        if self.pool is None:
            fut: cf.Future = cf.Future()
            try:
                fut.set_result(fn(*args))
            except BaseException as exc:
                fut.set_exception(exc)
            return fut
        return self.pool.submit(fn, *args)

    def wait_any(self, futures: list[Any]) -> set[Any]:
        done, _ = cf.wait(futures, return_when=cf.FIRST_COMPLETED)
        return set(done)

    @staticmethod
    def result(fut: Any) -> Any:
        return fut.result()

    def close(self) -> None:
        if self.pool is not None:
            self.pool.shutdown(wait=True, cancel_futures=True)


class _DaskExecutor(_Executor):
    """dask.distributed: a given scheduler, or a LocalCluster of ``jobs`` worker processes."""

    def __init__(self, jobs: int, scheduler: str | None) -> None:
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise InputError(None, "--executor dask needs the cluster extra "
                                   "(pip install 'imitate[cluster]')") from None
        self.jobs = max(1, jobs)
        self.pool = None
        self.cluster = None
        if scheduler is None:
            # our own cluster's workers report through their futures; what they log on their
            # own (a heartbeat that races the shutdown after a failed stage prints a
            # traceback) is noise on the one-line error contract: their logging is quieted
            # (the workers inherit the environment when they are spawned, here)
            with _quiet_workers():
                self.cluster = LocalCluster(n_workers=self.jobs, threads_per_worker=1,
                                            processes=True, dashboard_address=None,
                                            host="127.0.0.1")
            self.client = Client(self.cluster)
        else:
            try:
                self.client = Client(scheduler, timeout=20)
            except OSError as exc:
                raise InputError(None, f"cannot reach the Dask scheduler {scheduler} "
                                       f"({exc})") from None
        workers = len(self.client.scheduler_info().get("workers", {})) or self.jobs
        self._slots = max(1, workers)

    @property
    def slots(self) -> int:
        return self._slots

    def submit(self, fn: Callable[..., Any], *args: Any) -> Any:
        return self.client.submit(fn, *args, pure=False)

    def wait_any(self, futures: list[Any]) -> set[Any]:
        from distributed import wait

        done, _ = wait(futures, return_when="FIRST_COMPLETED")
        return set(done)

    def close(self) -> None:
        import logging

        log = logging.getLogger("distributed")
        level = log.level
        log.setLevel(logging.CRITICAL)  # the teardown's connection errors are not the user's
        try:
            self.client.close()
            if self.cluster is not None:
                self.cluster.close()
        finally:
            log.setLevel(level)


@contextlib.contextmanager
def _quiet_workers() -> Iterator[None]:
    """Spawn worker processes with distributed's logging at CRITICAL (restored after)."""
    key = "DASK_DISTRIBUTED__LOGGING__DISTRIBUTED"
    old = os.environ.get(key)
    os.environ[key] = "critical"
    try:
        yield
    finally:
        if old is None:
            os.environ.pop(key, None)
        else:
            os.environ[key] = old


class _Progress:
    """A one-line progress bar on stderr, only when stderr is a terminal."""

    def __init__(self, total: int) -> None:
        self.total = total
        self.done = 0
        self.on = sys.stderr.isatty()

    def step(self) -> None:
        self.done += 1
        if self.on:
            width = 30
            filled = int(width * self.done / max(self.total, 1))
            sys.stderr.write(f"\r[{'#' * filled}{'.' * (width - filled)}] "
                             f"{self.done}/{self.total}")
            if self.done == self.total:
                sys.stderr.write("\n")
            sys.stderr.flush()


def run_graph(
    graph: Graph,
    jobs: int = 1,
    force: bool = False,
    executor: str = "local",
    scheduler: str | None = None,
    report: Callable[[NodeResult], None] | None = None,
) -> list[NodeResult]:
    """Run every node of ``graph``; returns one result per node in completion order.

    Raises
    ------
    InputError
        Before anything runs, when a node's parameters are wrong.
    """
    check_sources(graph)  # a missing recording stops it before anything runs
    for node in graph.nodes.values():  # bad parameters stop it too, before anything runs
        try:
            normalize_params(node.stage, node.params, names="key")
        except InputError as exc:
            raise InputError(exc.path, f"{node.id}: {exc.message}") from None
    run = _Run(graph, force, report)
    ex: _Executor = _DaskExecutor(jobs, scheduler) if executor == "dask" else _Executor(jobs)
    try:
        while run.pending or run.running:
            run.start_ready(ex)
            if run.running:
                run.collect(ex)
    finally:
        ex.close()
    return list(run.results.values())


class _Run:
    """The state of one run: what is pending, running and done."""

    def __init__(self, graph: Graph, force: bool,
                 report: Callable[[NodeResult], None] | None) -> None:
        self.graph, self.force, self.report = graph, force, report
        self.results: dict[str, NodeResult] = {}
        self.pending = dict(graph.nodes)
        self.running: dict[Any, tuple[Node, float]] = {}
        self.progress = _Progress(len(self.pending))

    def finish(self, res: NodeResult) -> None:
        self.results[res.node] = res
        self.progress.step()
        if self.report is not None:
            self.report(res)

    def start_ready(self, ex: _Executor) -> None:
        """Start every node whose upstream nodes are done (skip those downstream of a failure;
        a node whose output is cached with the same key is done at once)."""
        for node_id in list(self.pending):
            node = self.pending[node_id]
            ups = [self.results.get(u) for u in node.upstream]
            if any(u is None for u in ups):
                continue
            if any(u.status in ("failed", "skipped") for u in ups):
                del self.pending[node_id]
                self.finish(NodeResult(node_id, "skipped", summary="an upstream stage failed"))
                continue
            if len(self.running) >= ex.slots:
                break
            del self.pending[node_id]
            self._start(node, ex)

    def _start(self, node: Node, ex: _Executor) -> None:
        inputs = self.graph.inputs_of(node)
        start = time.perf_counter()
        try:
            prepared = provenance_for(node.stage, inputs, node.params)
        except InputError as exc:
            self.finish(NodeResult(node.id, "failed", summary=exc.line(), error=exc))
            return
        if (not self.force and cached_key(node.output) == prepared[0].cache_key
                and all(p.exists() for p in extra_outputs(node.stage, node.output,
                                                          node.params))):
            self.finish(NodeResult(node.id, "cached", time.perf_counter() - start))
            return
        node.output.parent.mkdir(parents=True, exist_ok=True)
        fut = ex.submit(_execute, node.stage, [os.fspath(p) for p in inputs],
                        os.fspath(node.output), node.params, prepared)
        self.running[fut] = (node, start)

    def collect(self, ex: _Executor) -> None:
        """Wait for running nodes and record how each ended."""
        for fut in ex.wait_any(list(self.running)):
            node, start = self.running.pop(fut)
            took = time.perf_counter() - start
            try:
                summary, error = ex.result(fut)
                if error is None:
                    self.finish(NodeResult(node.id, "ran", took, summary))
                else:
                    self.finish(NodeResult(node.id, "failed", took, error.line(), error))
            except Exception as exc:
                self.finish(NodeResult(node.id, "failed", took, f"{type(exc).__name__}: {exc}",
                                       exc))
