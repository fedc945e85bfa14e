"""hpea.distributed.sweep on a LocalCluster of 2 workers equals hpea.sweep exactly; the
merge refuses a missing, repeated or foreign shard."""

import numpy as np
import pytest

import hpea
import hpea.distributed

import distributed  # noqa: E402 (the suite needs dask.distributed: .ci/run installs it)

AXES = dict(
    actuators=["electric", "pneumatic"],
    speeds_m_per_s=[0.1, 0.2, 0.3, 0.4, 0.5],
    contact_distances_m=[0.5, 0.7],
    body_regions=["skull-and-forehead", "chest"],
)


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def assert_equal(a, b):
    assert list(a) == list(b)
    for k in a:
        assert a[k].dtype == b[k].dtype, k
        assert np.array_equal(a[k], b[k], equal_nan=a[k].dtype == np.float64), k


def test_dask_sweep_equals_the_single_machine_sweep(client):
    assert len(client.scheduler_info()["workers"]) == 2
    local = hpea.sweep(**AXES)
    for shards in (1, 3, 7):
        assert_equal(hpea.distributed.sweep(client, shards=shards, **AXES), local)


def test_merge_rules():
    parts = [hpea.distributed.run_shard((k, 3), **AXES) for k in (1, 2, 3)]
    assert_equal(hpea.distributed.merge_shards(parts[::-1]), hpea.sweep(**AXES))
    with pytest.raises(ValueError, match="missing"):
        hpea.distributed.merge_shards(parts[:2])
    with pytest.raises(ValueError, match="given twice"):
        hpea.distributed.merge_shards(parts + parts[:1])
    other = dict(AXES, speeds_m_per_s=[0.1, 0.2, 0.3, 0.4, 0.6])
    foreign = hpea.distributed.run_shard((3, 3), **other)
    with pytest.raises(ValueError, match="different sweep"):
        hpea.distributed.merge_shards(parts[:2] + [foreign])
    split_otherwise = hpea.distributed.run_shard((2, 4), **AXES)
    with pytest.raises(ValueError, match="does not split the sweep"):
        hpea.distributed.merge_shards([parts[0], split_otherwise])
    with pytest.raises(ValueError):
        hpea.distributed.merge_shards([])


def test_bad_input_raises_before_submitting(client):
    with pytest.raises(ValueError, match="shards"):
        hpea.distributed.sweep(client, shards=0, **AXES)
    with pytest.raises(ValueError, match="speeds"):
        hpea.distributed.sweep(client, shards=2, speeds_m_per_s=[0.1, 0.1])
