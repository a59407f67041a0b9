"""Hierarchical LTL specs: the model, validation, and the monitor that tracks every node."""

from hltl_env.errors import SpecError, SpecWarning
from hltl_env.spec.batch import BatchMonitor
from hltl_env.spec.model import (
    Agent,
    Proposition,
    Role,
    Spec,
    SpecLike,
    load_spec,
    save_spec,
    validate,
)
from hltl_env.spec.monitor import (
    DONE,
    FAILED,
    INACTIVE,
    PENDING,
    REWARDS,
    SEMANTICS,
    STATUS_NAMES,
    CompiledSpec,
    Monitor,
    advance_nodes,
)
from hltl_env.spec.source import SpecList, SpecSource

__all__ = [
    "DONE", "FAILED", "INACTIVE", "PENDING", "REWARDS", "SEMANTICS", "STATUS_NAMES", "Agent",
    "BatchMonitor",
    "CompiledSpec", "Monitor", "advance_nodes", "Proposition", "Role", "Spec", "SpecError", "SpecLike", "SpecList", "SpecSource", "SpecWarning",
    "load_spec", "save_spec", "validate",
]
