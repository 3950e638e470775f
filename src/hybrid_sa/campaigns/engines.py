"""Where a sweep's batches run (--pool): a local pool (threads, each a roslaunch with its own master; worker
processes for the in-process engine) or Ray.

Both engines take the same function and arguments (hybrid_sa.campaigns.sweep.run_batch) and hand back a
concurrent.futures.Future of (node, result), so the runner does not know which one it has:

- LocalEngine(jobs, processes): the pool of `jobs` threads of run_experiments --jobs (processes: worker
  processes instead, as run_experiments --engine inproc: in-process trials do not share one interpreter).
- RayEngine(jobs): an embedded Ray started here with num_cpus=jobs and a small object store
  (nothing to start by hand), or RayEngine(address=...) joining a running cluster (`auto` or
  HOST:PORT), whose CPUs then decide how many batches run at once. Each batch is one Ray task of one
  CPU; every node must have the setup of docs/sweeps.md ("Sweeps on a cluster") on the same checkout
  path (the task imports hybrid_sa and runs roslaunch there).

Ctrl-C: LocalEngine stops the launches of its threads; RayEngine cancels its tasks without force, so
each task gets a KeyboardInterrupt and stops its own roslaunch (and master) before it ends; then Ray
is shut down. A forced cancel would kill the worker and leave its roslaunch, in its own session,
running.
"""

import multiprocessing
import os
import signal
import socket
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

OBJECT_STORE_BYTES = 100 * 1024**2  # a batch's result (its series and logs) is a few MB: keep /dev/shm small
STOP_WAIT = 45.0  # [s] for cancelled tasks to stop their launches (runner.stop_processes: up to 20 s)
ADDRESS_TIMEOUT = 3.0  # [s] to reach a cluster's head before giving up
# "0": Ray on Linux takes 127.0.0.1 as its node address, as on Windows and macOS, instead of the
# machine's routable one; read when ray is imported. For the embedded Ray and a one-machine cluster.
LOOPBACK_ENV = "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"


class EngineError(RuntimeError):
    """The engine cannot start (Ray missing, cluster unreachable); the message says what to do."""


def _call(fn, *args):
    """(node, fn(*args)): the node is the Ray node id inside a Ray task, else "local"."""
    node = "local"
    try:
        import ray

        if ray.is_initialized():
            node = ray.get_runtime_context().get_node_id()[:8]
    except ImportError:
        pass
    # A Ray worker blocks SIGINT, and a child inherits the mask: roslaunch and its nodes would never see
    # the supervisor's SIGINT at the trial's end and would shut down only by SIGTERM after roslaunch's
    # time-outs (a trial of 14 s took 100). Unblocked while this thread starts the launches.
    from hybrid_sa.campaigns.runner import allow_launches, stop_launches

    if node != "local":
        allow_launches()  # a Ray worker runs one task at a time, and may have run a cancelled one
    blocked = signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    try:
        return node, fn(*args)
    except KeyboardInterrupt:  # ray.cancel: the task's launches must not outlive it
        stop_launches()
        raise
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, blocked)


class LocalEngine:
    """`jobs` threads on this machine."""

    name = "local"

    def __init__(self, jobs=1, processes=False):
        self.jobs = max(1, jobs)
        self.processes = processes
        self.pool = (
            ProcessPoolExecutor(max_workers=self.jobs, mp_context=multiprocessing.get_context("fork"))
            if processes
            else ThreadPoolExecutor(max_workers=self.jobs)
        )

    def describe(self):
        return "local pool, %d %s" % (self.jobs, "worker process(es)" if self.processes else "worker(s)")

    def submit(self, fn, *args):
        return self.pool.submit(_call, fn, *args)

    def interrupt(self):
        self.pool.shutdown(wait=False, cancel_futures=True)
        from hybrid_sa.campaigns.runner import stop_launches

        stop_launches()

    def close(self):
        self.pool.shutdown(wait=True, cancel_futures=True)


def check_address(address):
    """EngineError unless HOST:PORT answers within ADDRESS_TIMEOUT ("auto" is Ray's to find)."""
    if address == "auto":
        return
    host, sep, port = address.rpartition(":")
    if not sep or not port.isdigit():
        raise EngineError("--address %r: expected auto or HOST:PORT (the head's `ray start --head --port`)" % address)
    try:
        socket.create_connection((host or "127.0.0.1", int(port)), timeout=ADDRESS_TIMEOUT).close()
    except OSError as e:
        raise EngineError(
            "--address %s: no Ray head answers there (%s); start one with `ray start --head "
            '--port %s` (docs/sweeps.md "Sweeps on a cluster")' % (address, e, port)
        ) from None


class RayEngine:
    """An embedded local Ray of `jobs` CPUs, or the cluster at `address`."""

    name = "ray"

    def __init__(self, jobs=1, address=None):
        if not address:  # Ray's single-machine mode: its node address is 127.0.0.1 (docs/security.md: loopback)
            os.environ.setdefault(LOOPBACK_ENV, "0")
        try:
            import ray
        except ImportError:
            raise EngineError(
                "the Ray engine needs the `ray` package: `make sweep-setup` installs "
                "requirements-sweep.txt into .venv (or use --pool local)"
            ) from None
        if address:
            check_address(address)
        self.ray, self.address, self.refs = ray, address, []
        kwargs = dict(include_dashboard=False, logging_level="warning", configure_logging=True)
        try:
            if address:
                ray.init(address=address, **kwargs)
            else:
                ray.init(address="local", num_cpus=max(1, jobs), object_store_memory=OBJECT_STORE_BYTES, **kwargs)
        except (ConnectionError, RuntimeError, ValueError) as e:
            raise EngineError("Ray did not start%s: %s" % (" at " + address if address else "", e)) from None
        self.jobs = int(ray.cluster_resources().get("CPU", jobs))
        self.remote = ray.remote(num_cpus=1, max_retries=0)(_call)

    def describe(self):
        nodes = [n for n in self.ray.nodes() if n.get("Alive")]
        return "Ray %s (%s), %d node(s), %d CPU(s)" % (
            self.ray.__version__,
            self.address or "embedded",
            len(nodes),
            self.jobs,
        )

    def submit(self, fn, *args):
        ref = self.remote.remote(fn, *args)
        self.refs.append(ref)
        return ref.future()

    def interrupt(self):
        for ref in self.refs:
            try:
                self.ray.cancel(ref, force=False)
            except Exception:  # already finished or gone: nothing to stop
                pass
        try:  # let the tasks stop their launches (runner.stop_launches: up to 20 s)
            self.ray.wait(self.refs, num_returns=len(self.refs), timeout=STOP_WAIT)
        except Exception:
            pass

    def close(self):
        self.ray.shutdown()


def make_engine(name, jobs=1, address=None, processes=False):
    """The pool of --pool (ray unless local) and --address; processes: a local pool of worker processes."""
    if name == "local":
        if address:
            raise EngineError("--address joins a Ray cluster: it needs --pool ray")
        return LocalEngine(jobs, processes)
    return RayEngine(jobs, address)
