import pytest

TWO_STEP = {
    "name": "two_step",
    "map": "supermarket_regions",
    "agents": {"r1": {"start": "dock"}},
    "root": "t1",
    "nodes": {"t1": "F(t1_1 & F t1_2)", "t1_1": "F grocery_r1", "t1_2": "F pet_r1"},
}

TWO_ROBOTS = {
    "name": "two_robots",
    "map": "supermarket_regions",
    "agents": {"r1": {"start": "dock"}, "r2": {"start": "dock"}},
    "root": "t1",
    "nodes": {"t1": "F t1_1 & F t1_2", "t1_1": "F grocery_r1", "t1_2": "F health_r2"},
}


@pytest.fixture
def two_step():
    return dict(TWO_STEP)


@pytest.fixture
def two_robots():
    return dict(TWO_ROBOTS)
