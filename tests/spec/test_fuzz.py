"""Bad input never escapes as an internal traceback: the spec loader raises only SpecError."""

import contextlib
import warnings

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hltl_env.errors import HLTLError
from hltl_env.spec import load_spec

scalars = st.one_of(st.none(), st.booleans(), st.integers(-3, 3), st.text(max_size=12),
                    st.sampled_from(["F a", "t1", "dock", "r1", "F(t1_1 & F t1_2)", "G a",
                                     "F dock_r1", "supermarket", "(", "F t1"]))
values = st.recursive(scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=3), st.dictionaries(st.text(max_size=6), inner, max_size=3)),
    max_leaves=8)
keys = st.sampled_from(["name", "root", "nodes", "agents", "roles", "propositions", "map",
                        "instruction", "bogus"])
node_ids = st.sampled_from(["t1", "t1_1", "t1_2", "T", "1", "t1_1_1"])
formulas = st.one_of(st.text(alphabet="Fa t1_&|!()UXG", max_size=14), scalars)
specs = st.fixed_dictionaries(
    {"root": st.one_of(node_ids, scalars),
     "nodes": st.one_of(st.dictionaries(node_ids, formulas, max_size=4), values)},
    optional={"map": st.sampled_from(["supermarket", "supermarket_regions", "nowhere", 3]),
              "agents": st.one_of(st.dictionaries(st.sampled_from(["r1", "r2", "R", "r_1"]),
                                                  st.one_of(st.none(), values)), values),
              "propositions": st.one_of(st.dictionaries(st.sampled_from(["a", "b", "t1"]),
                                                        values), values),
              "roles": values}) | st.dictionaries(keys, values, max_size=5)


def quiet_load(x):
    with warnings.catch_warnings(), contextlib.suppress(HLTLError):
        warnings.simplefilter("ignore")
        load_spec(x)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(specs)
def test_random_spec_dicts_raise_only_project_errors(data):
    quiet_load(data)


@settings(max_examples=300, deadline=None)
@given(st.one_of(st.text(max_size=80), specs.map(lambda d: yaml.safe_dump(d)[:-3])))
def test_random_spec_files_raise_only_project_errors(tmp_path_factory, text):
    p = tmp_path_factory.mktemp("fuzz") / "spec.yaml"
    p.write_text(text)
    quiet_load(p)
