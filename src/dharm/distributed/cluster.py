"""Connecting to a Dask cluster: an existing client, a scheduler address, or a local cluster."""

from __future__ import annotations

import contextlib
import re

from dharm.errors import DharmError, InputError

__all__ = ["ClusterError", "connect", "session"]

_LOCAL = re.compile(r"^local(?::(\d+))?$")


class ClusterError(DharmError):
    """The Dask cluster could not be reached, or dask is not installed."""


def _distributed():
    try:
        import distributed
    except ImportError:
        raise ClusterError("dask.distributed is not installed: pip install 'dharm[dask]'") from None
    return distributed


def connect(spec, *, timeout: float = 10.0):
    """Return ``(client, owned)`` for `spec`; `owned` is True when dharm started the cluster.

    spec: a ``dask.distributed.Client`` (used as it is), ``"local"`` or ``"local:N"`` (a
        `LocalCluster` of N worker processes, one thread each; default one per core),
        or a scheduler address such as ``"tcp://10.0.0.5:8786"`` or ``"10.0.0.5:8786"``.
    timeout: seconds to wait for a remote scheduler.

    Raises ClusterError when the scheduler does not answer, InputError for a spec that is
    none of these.
    """
    distributed = _distributed()
    if isinstance(spec, distributed.Client):
        return spec, False
    if not isinstance(spec, str) or not spec.strip():
        raise InputError(
            f"dask: expected a Client, 'local', 'local:N' or a scheduler address, got {spec!r}"
        )
    spec = spec.strip()
    local = _LOCAL.match(spec)
    if local:
        import os

        workers = int(local.group(1)) if local.group(1) else (os.cpu_count() or 1)
        if workers < 1:
            raise InputError(f"dask: expected local:N with N ≥ 1 workers, got {spec!r}")
        cluster = distributed.LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",  # any free port: several clusters may run here
        )
        return distributed.Client(cluster), True
    address = spec if "://" in spec else f"tcp://{spec}"
    try:
        return distributed.Client(address, timeout=timeout), True
    # distributed's own words for an address it cannot parse (it asserts on some, '::').
    except (ValueError, AssertionError) as exc:
        raise InputError(
            f"dask: expected a Client, 'local', 'local:N' or a scheduler address host:port, "
            f"got {spec!r} ({exc})"
        ) from None
    except (OSError, TimeoutError) as exc:
        raise ClusterError(
            f"dask: no scheduler answered at {address} within {timeout:g} s ({exc}); "
            "start one with `dask scheduler` and workers with `dask worker ADDRESS`"
        ) from None


@contextlib.contextmanager
def session(spec):
    """Yield a client for `spec` (see `connect`); close what was opened here on exit."""
    client, owned = connect(spec)
    try:
        yield client
    finally:
        if owned:
            cluster = client.cluster
            client.close()
            if cluster is not None:
                cluster.close()
