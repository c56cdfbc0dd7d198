"""PlateDriver against wpg-rig-sim over TCP: the Learner's log is the mock's."""

import os
import re
import subprocess

import pytest

import wpg
from conftest import default_learner

SIM = os.environ.get("WPG_RIG_SIM")


@pytest.mark.skipif(not SIM, reason="WPG_RIG_SIM (the wpg-rig-sim executable) is not set")
def test_learner_over_plate_driver_writes_the_mocks_log(tmp_path):
    sim = subprocess.Popen([SIM, "--listen", "tcp://127.0.0.1:0", "--seed", "1"],
                           stdout=subprocess.PIPE, text=True)
    try:
        address = None
        for line in sim.stdout:
            if m := re.match(r"wpg-rig-sim: serving on (\S+)", line):
                address = m.group(1)
                break
        driver = wpg.PlateDriver(address)
        assert driver.info() == wpg.MockPlate(wpg.MockPlateParams(seed=1)).info()
        learner = default_learner(driver, trials=20)
        learner.set_log(tmp_path / "rig.csv")
        assert learner.run().ok == 20
        assert driver.stats().frames_received > 0
        del learner, driver
    finally:
        sim.terminate()
        sim.wait(timeout=10)
    mock = default_learner(wpg.MockPlate(wpg.MockPlateParams(seed=1)), trials=20)
    mock.set_log(tmp_path / "mock.csv")
    mock.run()
    assert (tmp_path / "rig.csv").read_bytes() == (tmp_path / "mock.csv").read_bytes()
