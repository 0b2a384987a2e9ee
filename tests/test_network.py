import xml.etree.ElementTree as ET

import libsumo
import numpy as np
import pytest
import sumolib

from sumo_nets.ring import RingEnv


@pytest.mark.parametrize("length", [222.3, 230.0, 260.0, 271.7])
def test_ring_length_matches_request(length):
    env = RingEnv(length=length)
    try:
        files = env.simulation.files(length)
    finally:
        env.close()
    net = sumolib.net.readNet(str(files.net))
    lap = sum(edge.getLength() for edge in net.getEdges())
    assert abs(lap - length) <= 0.5
    assert len(net.getEdges()) == 4 and all(edge.getLaneNumber() == 1 for edge in net.getEdges())


def test_sumocfg_sits_next_to_network_and_names_it():
    env = RingEnv()
    try:
        files = env.simulation.files(260.0)
    finally:
        env.close()
    assert files.sumocfg.parent == files.net.parent
    cfg = ET.parse(files.sumocfg).getroot()
    assert cfg.find("input/net-file").get("value") == files.net.name
    assert cfg.find("input/route-files").get("value") == files.routes.name
    assert cfg.find("processing/time-to-teleport").get("value") == "-1"


def test_humans_use_sumo_idm_with_seed_parameters():
    env = RingEnv()
    try:
        routes = ET.parse(env.simulation.files(260.0).routes).getroot()
    finally:
        env.close()
    human = next(v for v in routes.iter("vType") if v.get("id") == "human")
    expected = {
        "carFollowModel": "IDM",
        "maxSpeed": "30.0",
        "minGap": "2.0",
        "tau": "1.0",
        "accel": "1.0",
        "decel": "1.5",
        "delta": "4.0",
        "length": "5.0",
        "speedDev": "0",
    }
    assert {k: human.get(k) for k in expected} == expected
    vehicles = list(routes.iter("vehicle"))
    assert len(vehicles) == 22 and all(v.get("departSpeed") == "0" for v in vehicles)


def test_vehicles_start_evenly_spaced_at_rest_and_never_leave():
    # A long, sparse ring so that the traffic drives many laps within the episode.
    env = RingEnv(length=600.0, num_vehicles=6, warmup_s=0.0, horizon_s=200.0, noise=0.0)
    try:
        obs, info = env.reset(seed=0)
        spacing = np.diff(np.sort(info["positions"]))
        assert np.allclose(spacing, 100.0, atol=1e-6)
        assert np.all(info["speeds"] == 0.0)
        odometer_start = [libsumo.vehicle.getDistance(v) for v in env.simulation.ids]
        done = False
        while not done:
            obs, _, terminated, truncated, info = env.step(np.array([1.0], np.float32))
            done = terminated or truncated
            assert libsumo.vehicle.getIDCount() == 6
        laps = (np.array([libsumo.vehicle.getDistance(v) for v in env.simulation.ids]) - odometer_start) / 600.0
        assert laps.min() > 3, laps
        assert not terminated
    finally:
        env.close()
