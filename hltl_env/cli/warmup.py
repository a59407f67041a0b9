"""``hltl warmup``: compile every numba kernel into numba's on-disk cache, once.

The kernels (``cache=True``) compile on their first call, which costs a fresh install many
seconds at its first plan or vector-env step; ``make`` runs this once after installing, so the
first ``hltl plan`` loads them from the cache instead. The work below calls each kernel with the
argument types the package uses; ``kernels()`` lists the ones it must reach (a test checks that
``warm`` reaches every one).
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import time
from typing import Any

from hltl_env.cli import output
from hltl_env.cli.output import HelpFormatter

KERNEL_PACKAGES = ("hltl_env.world", "hltl_env.spec", "hltl_env.envs", "hltl_env.planning")


def add_command(sub: Any) -> None:
    """Add this command to the ``hltl`` sub-parsers."""
    p = sub.add_parser(
        "warmup", help="compile the numba kernels into the cache (make does it once)",
        description="Compile every numba kernel of the package into numba's on-disk cache "
                    "(next to the package, or NUMBA_CACHE_DIR), so that the first plan or "
                    "vector-env step of a fresh install does not wait for the compiler. "
                    "`make` runs it after installing; run it again after editing a kernel.",
        epilog="examples:\n  hltl warmup\n  NUMBA_CACHE_DIR=/tmp/nb hltl warmup",
        formatter_class=HelpFormatter)
    p.set_defaults(func=run)


def kernels() -> dict[str, Any]:
    """Every numba dispatcher defined in the package's modules, by ``module.name`` (helpers
    inlined into their callers excluded: they have no compiled code of their own)."""
    from numba.core.registry import CPUDispatcher

    out = {}
    for pkg in KERNEL_PACKAGES:
        for info in pkgutil.iter_modules(importlib.import_module(pkg).__path__, pkg + "."):
            mod = importlib.import_module(info.name)
            for name, obj in vars(mod).items():
                if isinstance(obj, CPUDispatcher) and obj.__module__ == info.name \
                        and obj.targetoptions.get("inline", "never") != "always":
                    out[f"{info.name}.{name}"] = obj
    return out


def warm() -> list[str]:
    """Call the package's kernels once each (a plan on the grid; the single and the vector
    env on both maps in neighbour and option mode, flat and graph observations); returns the
    ``kernels()`` still without compiled code (none, when this covers them all)."""
    import gymnasium as gym

    from hltl_env import envs, planning

    envs.register_envs()
    planning.plan("opp_task1", "supermarket", seed=0, budget=86_400)  # compiling is slow
    for world in ("supermarket", "supermarket_regions"):
        for mode in ("neighbor", "option"):
            for obs in ("flat", "graph"):
                spec = planning.SpecSampler(world) if obs == "graph" else "opp_task1"
                vec = gym.make_vec(envs.ENV_ID, num_envs=2, spec=spec, map=world,
                                   action_mode=mode, observation_mode=obs, pool_size=2,
                                   vectorization_mode="vector_entry_point")
                vec.reset(seed=0)
                for _ in range(3):
                    vec.step(vec.action_space.sample())
                vec.close()
                one = gym.make(envs.ENV_ID, spec="opp_task1", map=world, action_mode=mode,
                               observation_mode=obs)
                one.reset(seed=0)
                one.step(one.action_space.sample())
                one.close()
    return sorted(k for k, d in kernels().items() if not d.signatures)


def run(args: argparse.Namespace) -> int:
    t0 = time.perf_counter()
    missing = warm()
    n = len(kernels())
    output.console.print(f"compiled or loaded {n - len(missing)} of {n} kernels in "
                         f"{time.perf_counter() - t0:.0f} s")
    if missing:
        output.error_line("not reached: " + ", ".join(missing))
        return 1
    return 0
