"""Write a multi-task training run's weights as the package's pretrained policy (weights only).

    python scripts/export_pretrained.py runs/multitask/supermarket_regions-s0.zip
        # -> hltl_env/data/models/multitask-supermarket_regions.safetensors

Reads ``MODEL.zip`` without unpickling code (``rl.checkpoint``) and its ``MODEL.json``, and
writes ``rl.pretrained.export_weights``' safetensors file (tensors plus the run's settings in
the ``hltl`` header: seed, steps, map, node bound, team; the learning curve is left out) under
``hltl_env/data/models/<name>-<map>.safetensors``, which ``load_pretrained(name, map=...)``
and ``hltl run SPEC --policy pretrained:<name>`` read.
"""

from __future__ import annotations

import argparse
import sys


def main(argv: list[str] | None = None) -> int:
    from hltl_env.errors import HLTLError
    from hltl_env.rl import multitask as mt
    from hltl_env.rl.pretrained import MODELS_DIR, export_weights

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("model", help="a train_multitask.py checkpoint MODEL.zip (with MODEL.json)")
    p.add_argument("--name", default="multitask")
    p.add_argument("--out", default=None, help="file (default: the package's models folder)")
    args = p.parse_args(argv)
    try:
        policy, meta = mt.load_graph_model(args.model)
        out = args.out or MODELS_DIR / f"{args.name}-{meta['env']['map']}.safetensors"
        path = export_weights(policy, {**meta, "source": str(args.model)}, out)
    except HLTLError as e:
        sys.exit(f"export_pretrained.py: {e}")
    print(f"wrote {path} ({path.stat().st_size / 1024:.0f} KiB; {meta.get('steps', '?')} "
          f"steps, seed {meta.get('seed', '?')})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
