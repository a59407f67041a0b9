"""Reading a Stable-Baselines3 checkpoint without running code from it.

An SB3 ``.zip`` holds its weights as ``.pth`` files (SB3 reads them with torch's
``weights_only=True``) and its settings in ``data``: JSON, in which every item JSON cannot hold
(the spaces, the policy class, schedules, the last observation) is a base64 *pickle*. Unpickling
runs whatever the file's author put there, so a crafted ``data`` item executes code as soon as
``PPO.load`` reads it. Here:

- ``read_checkpoint`` opens the zip and parses ``data`` as JSON only;
- every pickled item is read by ``SafeUnpickler``, which resolves only an allow-list of globals
  (gymnasium spaces, numpy arrays and generators, SB3's schedules, the policy and buffer classes
  this project trains, containers); anything else (``exec``, ``os.system``, a function pickled
  by value) is a ``CheckpointError`` naming the file, the item and the global, *unless* the
  caller trusts the file (``trust=True``, ``hltl run --trust-checkpoint``), when the item is
  left to SB3's own unpickling;
- ``load_sb3`` hands the items read this way to ``Algo.load`` as ``custom_objects``, so SB3 never
  unpickles anything itself.

The spaces and the policy class come out as values, so callers check a checkpoint against the
env it is about to act in (``rl.policies``) before SB3 builds anything.
"""

from __future__ import annotations

import base64
import binascii
import io
import json
import pickle
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hltl_env.errors import HLTLError

TRUST_HINT = ("only if you trust the file, load it anyway with --trust-checkpoint "
              "(Python: trust=True)")

_SPACES = {"Box", "Discrete", "MultiDiscrete", "MultiBinary", "Dict", "Tuple"}
_NP_CORE = {"_reconstruct", "scalar", "_frombuffer"}
_RNG = {"__generator_ctor", "__bit_generator_ctor", "__randomstate_ctor"}
#: module -> names a checkpoint's pickled items may refer to (constructors of plain values)
SAFE_GLOBALS: dict[str, frozenset[str]] = {k: frozenset(v) for k, v in {
    "builtins": {"set", "frozenset", "slice", "complex", "tuple", "list", "dict", "bytearray",
                 "bytes", "int", "float", "bool", "str", "range"},
    "collections": {"OrderedDict", "deque"},
    "copyreg": {"_reconstructor"},
    "numpy": {"dtype", "ndarray"},
    "numpy.core.multiarray": _NP_CORE, "numpy._core.multiarray": _NP_CORE,
    "numpy.core.numeric": {"_frombuffer"}, "numpy._core.numeric": {"_frombuffer"},
    "numpy.random._pickle": _RNG,
    "numpy.random.bit_generator": {"SeedSequence", "__pyx_unpickle_SeedSequence"},
    "numpy.random._pcg64": {"PCG64", "PCG64DXSM"}, "numpy.random._mt19937": {"MT19937"},
    "numpy.random._philox": {"Philox"}, "numpy.random._sfc64": {"SFC64"},
    "numpy.random._generator": {"Generator"}, "numpy.random.mtrand": {"RandomState"},
    **{f"gymnasium.spaces.{m}": _SPACES for m in (
        "box", "discrete", "multi_discrete", "multi_binary", "dict", "tuple")},
    "gymnasium.spaces": _SPACES,
    "stable_baselines3.common.utils": {"FloatSchedule", "ConstantSchedule", "LinearSchedule"},
    "stable_baselines3.common.policies": {"ActorCriticPolicy", "MultiInputActorCriticPolicy",
                                          "ActorCriticCnnPolicy"},
    "stable_baselines3.dqn.policies": {"DQNPolicy", "MultiInputPolicy", "MlpPolicy"},
    "stable_baselines3.common.buffers": {"RolloutBuffer", "DictRolloutBuffer", "ReplayBuffer",
                                         "DictReplayBuffer"},
    "sb3_contrib.common.maskable.policies": {"MaskableActorCriticPolicy",
                                             "MaskableMultiInputActorCriticPolicy"},
    "sb3_contrib.common.maskable.buffers": {"MaskableRolloutBuffer",
                                            "MaskableDictRolloutBuffer"},
    "hltl_env.rl.graph_policy": {"GraphActorCriticPolicy"},
    "hltl_env.rl.smdp": {"SMDPRolloutBuffer", "SMDPDictRolloutBuffer"},
    "hltl_env.rl.multitask": {"SizeSortedRolloutBuffer"},
    "hltl_env.rl.dqn": {"CRMReplayBuffer"},
    "stable_baselines3.common.type_aliases": {"TrainFreq", "TrainFrequencyUnit"},
    "torch.nn.modules.activation": {"ReLU", "Tanh", "ELU", "LeakyReLU", "GELU", "SiLU"},
    "torch.optim.adam": {"Adam"},
}.items()}
_NP_DTYPES = ("numpy.dtypes", "numpy._core.dtypes")


class CheckpointError(HLTLError):
    """A checkpoint that cannot be read safely, or does not fit the env it should act in."""


class _Refused(Exception):
    def __init__(self, module: str, name: str):
        super().__init__(f"{module}.{name}")


class SafeUnpickler(pickle.Unpickler):
    """An unpickler that resolves only ``SAFE_GLOBALS`` (and numpy's dtype classes), plus
    ``extra`` (module -> names) a caller's own format needs."""

    def __init__(self, file: Any, extra: dict[str, set[str]] | None = None):
        super().__init__(file)
        self.extra = extra or {}

    def find_class(self, module: str, name: str) -> Any:
        if (name in SAFE_GLOBALS.get(module, ()) or name in self.extra.get(module, ())
                or (module in _NP_DTYPES and name.endswith("DType"))):
            return super().find_class(module, name)
        raise _Refused(module, name)


def safe_loads(raw: bytes, extra: dict[str, set[str]] | None = None) -> Any:
    """``pickle.loads`` limited to ``SAFE_GLOBALS`` (and ``extra``); ``_Refused`` names the
    first other global."""
    return SafeUnpickler(io.BytesIO(raw), extra).load()


def load_pickle_file(path: str | Path, what: str, extra: dict[str, set[str]] | None = None,
                     trust: bool = False) -> Any:
    """A pickle file of the project's own format read with ``SafeUnpickler`` (``extra``: the
    classes that format holds); ``trust``: plain ``pickle`` (runs whatever the file holds)."""
    try:
        raw = Path(path).read_bytes()
    except OSError as e:
        raise CheckpointError(f"{path}: cannot read the {what} ({e})") from None
    if trust:
        return pickle.loads(raw)  # noqa: S301 -- the caller trusts the file
    try:
        return safe_loads(raw, extra)
    except _Refused as e:
        raise CheckpointError(f"{path}: the {what} holds a pickled {e}, which loading would "
                              f"run; refused ({TRUST_HINT})") from None
    except (pickle.UnpicklingError, EOFError, ValueError, TypeError, AttributeError,
            ImportError, IndexError, KeyError, MemoryError) as e:
        raise CheckpointError(f"{path}: not a readable {what} ({type(e).__name__}: "
                              f"{str(e)[:120]})") from None


@dataclass
class Checkpoint:
    """What ``read_checkpoint`` found: ``data`` (the JSON items, pickled ones replaced by their
    safely read values), ``objects`` (those values, for ``Algo.load(custom_objects=...)``),
    ``untrusted`` (items left to SB3's unpickling because the caller trusts the file) and the
    ``.pth`` member names."""

    path: Path
    data: dict[str, Any]
    objects: dict[str, Any] = field(default_factory=dict)
    untrusted: list[str] = field(default_factory=list)
    members: list[str] = field(default_factory=list)

    @property
    def policy_class(self) -> str:
        """``module.Name`` of the policy class (or ``?`` when the file does not say)."""
        cls = self.objects.get("policy_class")
        if isinstance(cls, type):
            return f"{cls.__module__}.{cls.__qualname__}"
        item = self.data.get("policy_class")
        if isinstance(item, dict):
            return f"{item.get('__module__', '?')}.?"
        return "?"

    def weights(self, member: str = "policy") -> dict[str, Any]:
        """A state dict of the zip (``policy.pth``), read with torch's ``weights_only=True``."""
        import torch as th

        name = f"{member}.pth"
        if name not in self.members:
            raise CheckpointError(f"{self.path}: no {name} in the checkpoint (has "
                                  f"{', '.join(self.members) or 'no weights'})")
        try:
            with zipfile.ZipFile(self.path) as z, z.open(name) as f:
                out = th.load(io.BytesIO(f.read()), map_location="cpu", weights_only=True)
        except (pickle.UnpicklingError, RuntimeError, EOFError, zipfile.BadZipFile,
                OSError, ValueError) as e:
            raise CheckpointError(f"{self.path}: {name} is not a weights-only state dict "
                                  f"({str(e).splitlines()[0][:200]})") from None
        if not isinstance(out, dict) or not all(isinstance(k, str) for k in out):
            raise CheckpointError(f"{self.path}: {name} is not a state dict of named tensors")
        return out


def read_checkpoint(path: str | Path, trust: bool = False) -> Checkpoint:
    """Open an SB3 ``.zip`` and read its ``data`` without running code (module docstring).

    Raises ``CheckpointError`` for a missing or broken file, a ``data`` that is not a JSON
    object, and (unless ``trust``) a pickled item that refers to anything outside
    ``SAFE_GLOBALS``."""
    path = Path(path)
    try:
        with zipfile.ZipFile(path) as z:
            names = z.namelist()
            if "data" not in names:
                raise CheckpointError(f"{path}: not a Stable-Baselines3 checkpoint (no 'data' "
                                      "member in the zip)")
            if z.getinfo("data").file_size > 64 << 20:
                raise CheckpointError(f"{path}: its 'data' member is over 64 MiB")
            raw = z.read("data")
    except FileNotFoundError:
        raise CheckpointError(f"{path}: no such checkpoint file") from None
    except (zipfile.BadZipFile, OSError, EOFError) as e:
        raise CheckpointError(f"{path}: not a readable zip ({e})") from None
    try:
        data = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, ValueError) as e:
        raise CheckpointError(f"{path}: its 'data' is not JSON ({e})") from None
    if not isinstance(data, dict):
        raise CheckpointError(f"{path}: its 'data' is a JSON {type(data).__name__}, not an "
                              "object of settings")
    out = Checkpoint(path, dict(data), members=[n for n in names if n.endswith(".pth")])
    for key, item in data.items():
        if not (isinstance(item, dict) and ":serialized:" in item):
            continue
        try:
            value = safe_loads(base64.b64decode(str(item[":serialized:"]), validate=False))
        except _Refused as e:
            if trust:
                out.untrusted.append(key)
                continue
            raise CheckpointError(
                f"{path}: item {key!r} of its 'data' is a pickled object that refers to "
                f"{e}; loading it would run code from the file, so it is refused ({TRUST_HINT})"
            ) from None
        except (pickle.UnpicklingError, binascii.Error, EOFError, ValueError, TypeError,
                AttributeError, ImportError, IndexError, KeyError, MemoryError) as e:
            if trust:
                out.untrusted.append(key)
                continue
            raise CheckpointError(f"{path}: item {key!r} of its 'data' cannot be read "
                                  f"({type(e).__name__}: {str(e)[:120]})") from None
        out.objects[key] = value
        out.data[key] = value
    return out


def load_sb3(algo: Any, ckpt: Checkpoint, **kwargs: Any) -> Any:
    """``algo.load`` of a checkpoint read by ``read_checkpoint``: every pickled item it read goes
    in as a custom object, so SB3 unpickles only the items the caller chose to trust."""
    return algo.load(ckpt.path, device="cpu", custom_objects=dict(ckpt.objects), **kwargs)
